#include "pipeline/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {

double NiceTickStep(double lo, double hi, int target) {
  SAGITTA_CHECK(target > 0);
  const double span = hi - lo;
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : (f < 3.5 ? 2.0 : (f < 7.5 ? 5.0 : 10.0));
  return nice * mag;
}

cv::Mat RenderLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  cv::Mat img(o.height_px, o.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 36, bottom = 50;
  const cv::Rect area(left, top, o.width_px - left - right, o.height_px - top - bottom);
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  auto extend = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      xmin = std::min(xmin, xs[i]);
      xmax = std::max(xmax, xs[i]);
      ymin = std::min(ymin, ys[i]);
      ymax = std::max(ymax, ys[i]);
    }
  };
  for (const PlotSeries& s : series) extend(s.x, s.y);
  extend(o.band_x, o.band_low);
  extend(o.band_x, o.band_high);
  if (!std::isfinite(xmin)) {
    xmin = 0;
    xmax = 1;
    ymin = 0;
    ymax = 1;
  }
  if (xmax <= xmin) xmax = xmin + 1;
  if (ymax <= ymin) {
    ymin -= 1;
    ymax += 1;
  }
  const double ypad = 0.05 * (ymax - ymin);
  ymin -= ypad;
  ymax += ypad;
  auto px = [&](double x, double y) {
    return cv::Point2d(area.x + (x - xmin) / (xmax - xmin) * area.width,
                       area.y + area.height - (y - ymin) / (ymax - ymin) * area.height);
  };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  char buf[64];
  // Band.
  if (!o.band_x.empty()) {
    std::vector<cv::Point> poly;
    for (std::size_t i = 0; i < o.band_x.size(); ++i) poly.push_back(px(o.band_x[i], o.band_high[i]));
    for (std::size_t i = o.band_x.size(); i-- > 0;) poly.push_back(px(o.band_x[i], o.band_low[i]));
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(225, 225, 225), cv::LINE_AA);
  }
  // Grid and ticks.
  const double xs = NiceTickStep(xmin, xmax), ys = NiceTickStep(ymin, ymax);
  for (double x = std::ceil(xmin / xs) * xs; x <= xmax + 1e-9 * xs; x += xs) {
    const cv::Point2d p = px(x, ymin);
    cv::line(img, p, px(x, ymax), cv::Scalar(235, 235, 235), 1);
    std::snprintf(buf, sizeof buf, "%g", std::fabs(x) < 1e-12 ? 0.0 : x);
    cv::putText(img, buf, p + cv::Point2d(-12, 18), font, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (double y = std::ceil(ymin / ys) * ys; y <= ymax + 1e-9 * ys; y += ys) {
    const cv::Point2d p = px(xmin, y);
    cv::line(img, p, px(xmax, y), cv::Scalar(235, 235, 235), 1);
    std::snprintf(buf, sizeof buf, "%g", std::fabs(y) < 1e-12 ? 0.0 : y);
    cv::putText(img, buf, p + cv::Point2d(-55, 5), font, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  if (ymin < 0 && ymax > 0) cv::line(img, px(xmin, 0), px(xmax, 0), cv::Scalar(150, 150, 150), 1);
  cv::rectangle(img, area, cv::Scalar(80, 80, 80), 1);
  // Series.
  for (const PlotSeries& s : series) {
    SAGITTA_CHECK(s.x.size() == s.y.size(), s.label, ": x ", s.x.size(), " y ", s.y.size());
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() > 1) cv::polylines(img, run, false, s.colour_bgr, s.thickness, cv::LINE_AA);
      run.clear();
    };
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      run.push_back(px(s.x[i], s.y[i]));
    }
    flush();
  }
  // Labels and legend.
  cv::putText(img, o.title, cv::Point(left, 24), font, 0.6, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::putText(img, o.x_label, cv::Point(area.x + area.width / 2 - 40, o.height_px - 12), font, 0.5,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, o.y_label, cv::Point(4, top - 8), font, 0.45, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  int ly = area.y + 16;
  for (const PlotSeries& s : series) {
    if (s.label.empty()) continue;
    const cv::Point a(area.x + area.width - 170, ly);
    cv::line(img, a, a + cv::Point(24, 0), s.colour_bgr, 2, cv::LINE_AA);
    cv::putText(img, s.label, a + cv::Point(30, 5), font, 0.45, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    ly += 18;
  }
  return img;
}

void WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series,
                   const PlotOptions& options) {
  const cv::Mat img = RenderLinePlot(series, options);
  AtomicWriteWith(path, [&](const std::string& tmp) { return cv::imwrite(tmp, img); });
}

}  // namespace sagitta
