#include "tracker/video_frames.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "core/error.h"
#include "core/statistics.h"

namespace sagitta {

void FrameSamplingOptions::Check() const {
  if (!native) {
    SAGITTA_CHECK_OPTION(std::isfinite(rate_hz) && rate_hz > 0.0 && rate_hz <= 1000.0, "rate",
                         rate_hz, "in (0, 1000] Hz or 'native'");
  }
}

FrameSampler::FrameSampler(const std::filesystem::path& path, const FrameSamplingOptions& options)
    : path_(path), options_(options) {
  options_.Check();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(Cat(path.string(), ": video file does not exist or is not a file"));
  }
  // FFmpeg's own log lines ("moov atom not found", ...) must not precede or replace sagitta's
  // one-line message: OpenCV routes FFmpeg's log through its own logger at this level, and the
  // commands silence that logger. An explicit user setting is kept.
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  // Honour the container's display rotation (phone clips): frames come rotated as a player
  // shows them.
  if (!cap_.open(path.string(), cv::CAP_FFMPEG) || !cap_.isOpened()) {
    throw InputError(Cat(path.string(), ": cannot open as a video (FFmpeg could not read it)"));
  }
  cap_.set(cv::CAP_PROP_ORIENTATION_AUTO, 1);
  info_.width = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
  info_.height = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
  info_.nominal_fps = cap_.get(cv::CAP_PROP_FPS);
  info_.nominal_frames = static_cast<long long>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
  info_.backend = cap_.getBackendName();
  const double rot = cap_.get(cv::CAP_PROP_ORIENTATION_META);
  info_.rotation_deg = std::isfinite(rot) ? ((static_cast<int>(std::lround(rot)) % 360) + 360) % 360 : 0;
  if (info_.nominal_fps > 0.0 && info_.nominal_frames > 0) {
    info_.nominal_duration_s = static_cast<double>(info_.nominal_frames) / info_.nominal_fps;
  }
  // A container's frame count is an estimate read from its header; it sizes nothing here
  // (frames are streamed), but an absurd one is reported as it is, never trusted for allocation.
  if (info_.width <= 0 || info_.height <= 0) {
    throw InputError(Cat(path.string(), ": no video stream with a valid frame size"));
  }
  if (!(info_.nominal_fps > 0.0) || !std::isfinite(info_.nominal_fps)) {
    throw InputError(Cat(path.string(), ": video stream reports no frame rate (fps = ",
                         info_.nominal_fps, ")"));
  }
  period_s_ = 1.0 / info_.nominal_fps;
  // The container's rate is an average that understates the nominal rate when frames are
  // missing (25 fps with drops reads 23.75): a coarse check here, the exact one in Next() once
  // the real frame interval is measured.
  if (!options_.native && options_.rate_hz > info_.nominal_fps * 1.15 + 1e-9) {
    throw InputError(Cat("option rate = ", options_.rate_hz, ": must be <= the frame rate of ",
                         path.string(), " (", info_.nominal_fps, " fps), or 'native'"));
  }
}

double FrameSampler::output_rate_hz() const {
  if (!options_.native) return options_.rate_hz;
  const double p = stats_.median_dt_s > 0 ? stats_.median_dt_s : period_s_;
  return 1.0 / p;
}

bool FrameSampler::Next(cv::Mat& bgr, long long* frame_index, double* time_s) {
  if (finished_) return false;
  while (cap_.grab()) {
    const long long index = next_index_++;
    ++stats_.decoded;
    double ms = cap_.get(cv::CAP_PROP_POS_MSEC);
    double t;
    if (!first_grabbed_) {
      first_grabbed_ = true;
      t0_ms_ = ms;
      t = 0.0;
    } else {
      t = (ms - t0_ms_) * 1e-3;
      // OpenCV 4.6 reports pts 0 for the frames drained from the decoder at the end of a clip
      // with B-frames (measured: the last 2 frames of an x264 clip). A timestamp that falls back
      // to the very start is that bug, not a real time: continue the clip's period and count it.
      if (ms <= t0_ms_ && last_t_s_ > 0.0) {
        t = last_t_s_ + period_s_;
        ++stats_.timestamps_repaired;
      }
      const double dt = t - last_t_s_;
      if (dt <= 0.25 * period_s_) {
        ++stats_.duplicated;
        continue;  // a duplicate never becomes a sample
      }
      dts_.push_back(dt);
      // The container's rate is an average that drops and edits distort; once a few intervals
      // are known, the selection window uses their median instead.
      if (dts_.size() == 16) {
        std::vector<double> v = dts_;
        std::nth_element(v.begin(), v.begin() + 8, v.end());
        // Mean of the intervals that are not drops: the nominal period also for a clip whose
        // intervals alternate (variable frame rate).
        double sum = 0;
        int n = 0;
        for (double d : dts_)
          if (d <= 1.5 * v[8]) { sum += d; ++n; }
        period_s_ = sum / n;
        if (!options_.native && options_.rate_hz * period_s_ > 1.02) {
          throw InputError(Cat("option rate = ", options_.rate_hz, ": must be <= the frame rate of ",
                               path_.string(), " (", 1.0 / period_s_, " fps), or 'native'"));
        }
      }
      if (dt > 1.5 * period_s_) stats_.dropped += std::lround(dt / period_s_) - 1;
    }
    last_t_s_ = t;

    bool take = false;
    if (options_.native) {
      take = true;
    } else {
      const double r = options_.rate_hz;
      // Skip targets whose window has already passed without a frame.
      while (static_cast<double>(target_) / r + 0.5 * period_s_ <= t + 1e-9) {
        ++target_;
        ++stats_.missed_targets;
      }
      const double tk = static_cast<double>(target_) / r;
      if (t >= tk - 0.5 * period_s_ - 1e-9) {
        take = true;
        ++target_;
      }
    }
    if (!take) continue;
    if (!cap_.retrieve(bgr)) {
      throw ProcessingError(Cat(path_.string(), ": frame ", index, " could not be decoded"));
    }
    if (bgr.empty() || bgr.type() != CV_8UC3) {
      throw ProcessingError(Cat(path_.string(), ": frame ", index, " decoded to an unexpected format"));
    }
    ++stats_.selected;
    *frame_index = index;
    *time_s = t;
    return true;
  }
  finished_ = true;
  // Targets after the last frame are not "missed": the clip simply ended.
  FinishStats();
  if (stats_.decoded == 0) {
    throw InputError(Cat(path_.string(), ": no decodable video frame"));
  }
  // A stream that ends early (a cut or truncated file) is processed as what it holds, and said.
  const long long have = stats_.decoded + stats_.dropped;
  const long long tolerance = std::max(2LL, info_.nominal_frames / 100);
  if (info_.nominal_frames > 0 && have + tolerance < info_.nominal_frames) {
    stats_.truncated = true;
    stats_.frames_short = info_.nominal_frames - have;
    stats_.warning = Cat(path_.string(), ": the video stream ends after ", stats_.decoded, " frames (",
                         last_t_s_ + period_s_, " s) but the container states ", info_.nominal_frames,
                         " frames (", info_.nominal_duration_s, " s): a cut or truncated file?");
    if (options_.strict) throw InputError(stats_.warning + " (--strict)");
  }
  return false;
}

void FrameSampler::FinishStats() {
  if (dts_.empty()) return;
  stats_.median_dt_s = UpperMedian(dts_);
  stats_.min_dt_s = *std::min_element(dts_.begin(), dts_.end());
  stats_.max_dt_s = *std::max_element(dts_.begin(), dts_.end());
  // Variable frame rate: intervals that are neither ~P nor a whole multiple of it (a drop).
  long long irregular = 0;
  for (double dt : dts_) {
    const double m = std::max(1.0, std::round(dt / stats_.median_dt_s));
    if (std::abs(dt - m * stats_.median_dt_s) > 0.05 * stats_.median_dt_s) ++irregular;
  }
  stats_.variable_frame_rate = irregular > 0;
}

FrameProgress::FrameProgress(ProgressCallback callback, std::string task, const FrameSampler& sampler)
    : callback_(std::move(callback)), task_(std::move(task)) {
  const double frames = sampler.info().nominal_duration_s * sampler.output_rate_hz();
  total_ = std::isfinite(frames) && frames > 0 && frames < 1e8 ? static_cast<int>(std::lround(frames)) : 0;
  step_ = std::max(1, total_ / 100);
}

void FrameProgress::Frame() {
  ++done_;
  if (!callback_ || (done_ != 1 && done_ % step_ != 0)) return;
  callback_({task_, "frames", done_, std::max(total_, done_), false});
}

}  // namespace sagitta
