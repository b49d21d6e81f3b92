#include "core/video_encoder.h"

#include <sys/wait.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.h"

namespace sagitta {
namespace {
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}
}  // namespace

VideoEncoder::VideoEncoder(const std::filesystem::path& path, const VideoEncoderOptions& options)
    : options_(options) {
  SAGITTA_CHECK(options.width > 0 && options.height > 0 && options.fps > 0 && std::isfinite(options.fps));
  path_ = path.string();
  log_path_ = path;
  log_path_ += ".ffmpeg.log";
  std::ostringstream cmd;
  // -threads 1 and the x264 thread parameters make the encode deterministic; bitexact keeps
  // library version strings out of the container.
  cmd << "ffmpeg -hide_banner -nostdin -loglevel error -y -f rawvideo -pix_fmt bgr24 -s "
      << options.width << "x" << options.height << " -framerate " << std::setprecision(17) << options.fps
      << " -i pipe:0 -an";
  if (options.width % 2 != 0 || options.height % 2 != 0) cmd << " -vf " << ShellQuote("pad=ceil(iw/2)*2:ceil(ih/2)*2");
  cmd << " -c:v libx264 -preset " << options.preset << " -crf " << options.crf
      << " -g " << options.gop << " -pix_fmt yuv420p -threads 1"
      << " -x264-params threads=1:lookahead-threads=1:sliced-threads=0"
      << " -fflags +bitexact -flags:v +bitexact -map_metadata -1 -movflags +faststart -f mp4 "
      << ShellQuote(path.string()) << " 2> " << ShellQuote(log_path_.string());
  // A dying ffmpeg must give an error, not kill this process with SIGPIPE.
  old_sigpipe_ = std::signal(SIGPIPE, SIG_IGN);
  pipe_ = popen(cmd.str().c_str(), "w");
  if (pipe_ == nullptr) {
    std::signal(SIGPIPE, old_sigpipe_);
    throw ProcessingError("cannot start ffmpeg (is it installed?)");
  }
}

VideoEncoder::~VideoEncoder() {
  if (pipe_ != nullptr) pclose(pipe_);
  std::signal(SIGPIPE, old_sigpipe_ == SIG_ERR ? SIG_DFL : old_sigpipe_);
  std::error_code ec;
  std::filesystem::remove(log_path_, ec);
}

std::string VideoEncoder::FirstLogLine() const {
  std::ifstream log(log_path_);
  std::string first;
  std::getline(log, first);
  return first.empty() ? std::string("no message (is the ffmpeg executable installed?)") : first;
}

void VideoEncoder::Write(const std::uint8_t* bgr, std::size_t row_step) {
  SAGITTA_CHECK(pipe_ != nullptr, "write after Finish");
  const std::size_t row_bytes = static_cast<std::size_t>(options_.width) * 3;
  SAGITTA_CHECK(bgr != nullptr && row_step >= row_bytes);
  for (int y = 0; y < options_.height; ++y) {
    if (std::fwrite(bgr + y * row_step, 1, row_bytes, pipe_) != row_bytes) {
      throw ProcessingError(Cat("ffmpeg stopped accepting frames for ", path_, ": ", FirstLogLine()));
    }
  }
}

void VideoEncoder::Finish() {
  SAGITTA_CHECK(pipe_ != nullptr, "Finish twice");
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    throw ProcessingError(Cat("ffmpeg failed writing ", path_, " (exit status ", status, "): ", FirstLogLine()));
  }
}

}  // namespace sagitta
