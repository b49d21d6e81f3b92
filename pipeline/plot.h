// Minimal headless line plots (PNG via OpenCV drawing) for the report: no plotting library is in
// Debian's C++ set that works headless without a display or Python, and the report needs only
// labelled time-series lines.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sagitta {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // same size; NaN samples break the line
  cv::Scalar colour_bgr{200, 80, 20};
  int thickness = 2;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 900, height_px = 420;
  // Shaded band (e.g. a normative mean +- 1 SD) drawn behind the series; empty = none.
  std::vector<double> band_x, band_low, band_high;
};

// Renders the plot into an image (axes with ticks at "nice" steps, legend).
cv::Mat RenderLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);
// Renders and writes a PNG atomically.
void WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series,
                   const PlotOptions& options);

// "Nice" tick step (1, 2 or 5 x 10^k) giving about `target` ticks over [lo, hi].
double NiceTickStep(double lo, double hi, int target = 6);

}  // namespace sagitta
