// H.264 encoding by piping raw BGR frames into the `ffmpeg` executable (libx264, yuv420p, MP4).
// Deterministic: x264 runs single-threaded with fixed settings and the muxer in bitexact mode, so
// the same frames give byte-identical files.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace sagitta::synth {

struct VideoEncoderOptions {
  int width = 1280, height = 720;  // px
  int fps = 25;
  int crf = 20;                    // x264 constant rate factor (0..51; lower = better)
  std::string preset = "veryfast";
  int gop = 50;                    // keyframe interval, frames
};

class VideoEncoder {
 public:
  // Starts `ffmpeg` writing to `path` (overwritten). ProcessingError if it cannot start.
  VideoEncoder(const std::filesystem::path& path, const VideoEncoderOptions& options);
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  // Appends one frame (CV_8UC3, width x height). ProcessingError if ffmpeg went away.
  void Write(const cv::Mat& bgr);
  // Flushes and waits for ffmpeg; ProcessingError (with ffmpeg's message) if it failed.
  void Finish();

 private:
  VideoEncoderOptions options_;
  std::filesystem::path log_path_;
  FILE* pipe_ = nullptr;
  void (*old_sigpipe_)(int) = nullptr;
};

}  // namespace sagitta::synth
