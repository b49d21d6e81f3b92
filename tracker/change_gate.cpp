#include "tracker/change_gate.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta {

void ChangeGateOptions::Check() const {
  SAGITTA_CHECK_OPTION(noise_sigma >= 0.0 && std::isfinite(noise_sigma), "noise_sigma", noise_sigma, ">= 0");
  SAGITTA_CHECK_OPTION(max_interval_s > 0.0, "max_interval_s", max_interval_s, "> 0");
}

ChangeGate::ChangeGate(const ChangeGateOptions& options) : options_(options) {
  options_.Check();
  level_ = std::max(kMinLevel, kNoiseSigmas * std::sqrt(2.0) * options_.noise_sigma / kBlock);
}

bool ChangeGate::NeedsSearch(const cv::Mat& bgr, double time_s) {
  SAGITTA_CHECK(bgr.type() == CV_8UC3, "expected a BGR image");
  // Block means first, then grey (the conversion on 1/16 of the pixels).
  cv::resize(bgr, grey_, cv::Size(std::max(1, bgr.cols / kBlock), std::max(1, bgr.rows / kBlock)), 0, 0,
             cv::INTER_AREA);
  cv::cvtColor(grey_, small_, cv::COLOR_BGR2GRAY);
  bool search = !have_reference_ || small_.size() != reference_.size() ||
                time_s - reference_time_s_ >= options_.max_interval_s - 1e-9;
  if (!search) {
    cv::absdiff(small_, reference_, diff_);
    double peak = 0.0;
    cv::minMaxLoc(diff_, nullptr, &peak);
    search = peak > level_;
  }
  if (!search) {
    ++skipped_;
    return false;
  }
  small_.copyTo(reference_);
  reference_time_s_ = time_s;
  have_reference_ = true;
  return true;
}

}  // namespace sagitta
