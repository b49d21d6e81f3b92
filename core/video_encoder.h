// H.264 encoding by piping raw BGR frames into the `ffmpeg` executable (libx264, yuv420p, MP4).
// Deterministic: x264 runs single-threaded with fixed settings and the muxer in bitexact mode, so
// the same frames give byte-identical files.
//
// Why not cv::VideoWriter: OpenCV 4.6's FFmpeg writer runs libx264 at its default preset
// ("medium", trellis quantisation, one thread per core) and passes no codec options through
// (OPENCV_FFMPEG_WRITER_OPTIONS does not reach the encoder: measured, same file). For the overlay
// video that cost 2.2 s of CPU per 4 s clip, half of a whole `sagitta run`; `veryfast` at one
// thread costs 0.8 s and gives a smaller file (docs/performance.md). The encoder runs in its own
// process, so it overlaps with the caller's drawing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace sagitta {

struct VideoEncoderOptions {
  int width = 1280, height = 720;  // px of the frames written
  double fps = 25;                 // frames per second in the file
  int crf = 20;                    // x264 constant rate factor (0..51; lower = better)
  std::string preset = "veryfast";
  int gop = 50;                    // keyframe interval, frames
};

class VideoEncoder {
 public:
  // Starts `ffmpeg` writing to `path` (overwritten). ProcessingError if it cannot start. Odd
  // frame sizes are padded by one black row / column (yuv420p needs even sizes).
  VideoEncoder(const std::filesystem::path& path, const VideoEncoderOptions& options);
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  // Appends one frame: `height` rows of `width` BGR pixels (3 bytes each), row r at
  // bgr + r * row_step. ProcessingError if ffmpeg went away.
  void Write(const std::uint8_t* bgr, std::size_t row_step);
  // Flushes and waits for ffmpeg; ProcessingError (with ffmpeg's message) if it failed.
  void Finish();

 private:
  std::string FirstLogLine() const;  // ffmpeg's first message, or a hint when it said nothing

  VideoEncoderOptions options_;
  std::string path_;                  // the file written, for messages
  std::filesystem::path log_path_;
  FILE* pipe_ = nullptr;
  void (*old_sigpipe_)(int) = nullptr;
};

}  // namespace sagitta
