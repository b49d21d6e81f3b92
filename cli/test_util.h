// Test helper: runs the real `sagitta` executable (path compiled in as SAGITTA_EXE).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace sagitta::testing {

struct RunResult {
  int code = -1;       // exit code, -1 if killed by a signal
  std::string output;  // stdout + stderr
};

inline RunResult RunSagitta(const std::string& args) {
  const std::string cmd = std::string(SAGITTA_EXE) + " " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace sagitta::testing
