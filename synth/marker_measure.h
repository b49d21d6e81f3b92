// Test helpers: measure rendered markers in an image (used by the synth tests only).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

namespace sagitta::synth::testing {

// Grey value used to find white markers: the minimum over B, G, R (skin and clothes have at
// least one dark channel; white markers none).
inline double MinChannel(const cv::Mat& img, int x, int y) {
  if (img.channels() == 1) return img.at<uchar>(y, x);
  const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
  return std::min({p[0], p[1], p[2]});
}

// Intensity-weighted centroid of the bright blob around `guess` within `radius` px: weights are
// the grey value above the half level between the window's border median and its peak.
inline cv::Point2d MarkerCentroid(const cv::Mat& img, cv::Point2d guess, double radius) {
  const int x0 = std::max(0, int(std::floor(guess.x - radius))), x1 = std::min(img.cols - 1, int(std::ceil(guess.x + radius)));
  const int y0 = std::max(0, int(std::floor(guess.y - radius))), y1 = std::min(img.rows - 1, int(std::ceil(guess.y + radius)));
  std::vector<double> border;
  double peak = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double g = MinChannel(img, x, y);
      peak = std::max(peak, g);
      if (y == y0 || y == y1 || x == x0 || x == x1) border.push_back(g);
    }
  }
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  const double bg = border[border.size() / 2];
  const double thr = bg + 0.5 * (peak - bg);
  double sw = 0, sx = 0, sy = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double w = MinChannel(img, x, y) - thr;
      if (w <= 0) continue;
      sw += w, sx += w * x, sy += w * y;
    }
  }
  return sw > 0 ? cv::Point2d(sx / sw, sy / sw) : cv::Point2d(NAN, NAN);
}

// Fraction of the pixels within `r` of `c` that look like a white marker (min channel > level).
inline double BrightFraction(const cv::Mat& img, cv::Point2d c, double r, double level = 200) {
  int n = 0, bright = 0;
  for (int y = int(std::floor(c.y - r)); y <= int(std::ceil(c.y + r)); ++y) {
    for (int x = int(std::floor(c.x - r)); x <= int(std::ceil(c.x + r)); ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      if (std::hypot(x - c.x, y - c.y) > r) continue;
      ++n;
      if (MinChannel(img, x, y) > level) ++bright;
    }
  }
  return n > 0 ? double(bright) / n : 0.0;
}

}  // namespace sagitta::synth::testing
