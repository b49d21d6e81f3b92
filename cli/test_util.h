// Test helper: runs the real `sagitta` executable (path compiled in as SAGITTA_EXE).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace sagitta::testing {

struct RunResult {
  int code = -1;         // exit code, -1 if killed by a signal
  std::string output;    // stdout + stderr, without the progress lines
  std::string progress;  // the progress lines ("sagitta <task>: [done/total] ...", stderr not a terminal)
};

// Moves the progress printer's plain lines (cli/progress_printer.h) out of `output`: messages and
// results are checked without them (an error is still one line), progress on its own.
inline std::string SplitProgress(std::string* output) {
  std::string kept, progress;
  std::size_t start = 0;
  while (start < output->size()) {
    std::size_t end = output->find('\n', start);
    end = end == std::string::npos ? output->size() : end + 1;
    const std::string line = output->substr(start, end - start);
    const std::size_t colon = line.find(": [");
    const bool is_progress = line.rfind("sagitta ", 0) == 0 && colon != std::string::npos &&
                             line.find(' ', 8) == colon + 1 && line.find("] ", colon) != std::string::npos;
    (is_progress ? progress : kept) += line;
    start = end;
  }
  *output = kept;
  return progress;
}

// Runs `sagitta ARGS` (a shell command line); with timeout_s > 0 it is killed after that many
// seconds (code -1: a hang).
inline RunResult RunSagitta(const std::string& args, int timeout_s = 0) {
  const std::string cmd = (timeout_s > 0 ? "timeout -s KILL " + std::to_string(timeout_s) + " " : std::string()) +
                          SAGITTA_EXE + " " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.progress = SplitProgress(&r.output);
  return r;
}

// The test fixtures rendered at test time (testdata/CMakeLists.txt): the sample dataset and
// `sagitta run` from its calibration images.
inline const std::filesystem::path kSynthDefault =
    std::filesystem::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default";
inline const std::filesystem::path kRunDefault =
    std::filesystem::path(SAGITTA_BINARY_DIR) / "testdata" / "run_default";

// An empty scratch directory SAGITTA_BINARY_DIR/<suite>/<name> (removed and made anew).
inline std::filesystem::path ScratchDir(const std::string& suite, const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(SAGITTA_BINARY_DIR) / suite / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Lines of a command's output (newline characters).
inline int LineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A whole file's bytes ("" if it cannot be read).
inline std::string FileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace sagitta::testing
