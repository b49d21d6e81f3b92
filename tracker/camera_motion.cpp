#include "tracker/camera_motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"
#include "core/statistics.h"

namespace sagitta {

CameraMotion::CameraMotion(const CameraMotionOptions& options) : options_(options) {
  SAGITTA_CHECK(options.work_width_px >= 32 && options.max_corners >= 16 && options.moved_px > 0 &&
                options.interval_s >= 0 &&
                options.rekey_fraction > 0 && options.rekey_fraction < 0.5 && options.min_followed > 0 &&
                options.min_followed <= 1);
}

namespace {
constexpr int kGridCells = 4;
// Corners whose displacements agree within this (work px) move together.
constexpr double kAgreePx = 0.5;
}  // namespace

void CameraMotion::SetKey(cv::Point2d shift_from_first) {
  key_ = grey_.clone();
  key_shift_ = shift_from_first;
  key_corners_.clear();
  // Corners from every cell of a 4 x 4 grid (quality relative to the cell's best): the walker's
  // strong edges then hold only the corners of the few cells it covers, not all of them.
  const int g = kGridCells;
  for (int cy = 0; cy < g; ++cy)
    for (int cx = 0; cx < g; ++cx) {
      const cv::Rect cell(cx * key_.cols / g, cy * key_.rows / g, key_.cols / g, key_.rows / g);
      std::vector<cv::Point2f> c;
      cv::goodFeaturesToTrack(key_(cell), c, std::max(1, options_.max_corners / (g * g)), 0.01, 4);
      for (const cv::Point2f& p : c) key_corners_.push_back(p + cv::Point2f(cell.tl()));
    }
}


void CameraMotion::Add(const cv::Mat& bgr, double t) {
  SAGITTA_CHECK(bgr.type() == CV_8UC3 && !bgr.empty());
  if (frames_ > 0 && t - last_t_ < options_.interval_s - 1e-9) return;
  if (frames_ == 0) first_t_ = t;
  last_t_ = t;
  const int w = std::min(options_.work_width_px, bgr.cols);
  const int h = std::max(8, static_cast<int>(std::lround(static_cast<double>(bgr.rows) * w / bgr.cols)));
  scale_ = static_cast<double>(bgr.cols) / w;
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  cv::cvtColor(small, grey_, cv::COLOR_BGR2GRAY);
  ++frames_;
  if (key_.empty()) {
    SetKey({0, 0});
    return;
  }
  cv::Point2d d(0, 0);
  size_t followed = 0;
  if (!key_corners_.empty()) {
    std::vector<cv::Point2f> now;
    std::vector<uchar> ok;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(key_, grey_, key_corners_, now, ok, err, cv::Size(13, 13), 3);
    std::vector<double> dx, dy;
    for (size_t k = 0; k < now.size(); ++k) {
      if (!ok[k]) continue;
      dx.push_back(now[k].x - key_corners_[k].x);
      dy.push_back(now[k].y - key_corners_[k].y);
    }
    // The largest group of corners moving together (within kAgreePx of one another) is the
    // background: corners the walker covered move alone or with the walker, a smaller group.
    auto agrees = [&](size_t q, size_t k) {
      return std::abs(dx[q] - dx[k]) <= kAgreePx && std::abs(dy[q] - dy[k]) <= kAgreePx;
    };
    size_t best_k = 0;
    for (size_t k = 0; k < dx.size(); ++k) {
      size_t agree = 0;
      for (size_t q = 0; q < dx.size(); ++q) agree += agrees(q, k);
      if (agree > followed) followed = agree, best_k = k;
    }
    if (followed > 0) {
      std::vector<double> gx, gy;
      for (size_t q = 0; q < dx.size(); ++q)
        if (agrees(q, best_k)) gx.push_back(dx[q]), gy.push_back(dy[q]);
      d = cv::Point2d(UpperMedian(gx), UpperMedian(gy));
    }
  }
  const cv::Point2d from_first = key_shift_ + d;
  total_ = from_first * scale_;
  max_shift_ = std::max(max_shift_, std::hypot(total_.x, total_.y));
  if (std::hypot(d.x, d.y) > options_.rekey_fraction * w ||
      followed < options_.min_followed * static_cast<double>(key_corners_.size()))
    SetKey(from_first);
}

CameraMotionSummary CameraMotion::Summary() const {
  CameraMotionSummary s;
  s.max_shift_px = max_shift_;
  s.final_shift_px = total_;
  s.frames = frames_;
  s.first_time_s = first_t_;
  s.last_time_s = last_t_;
  s.moved = max_shift_ > options_.moved_px;
  return s;
}

}  // namespace sagitta
