// Runs the real `sagitta` executable and checks exit codes and one-line messages.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using ::testing::HasSubstr;

struct Result {
  int code = -1;
  std::string output;  // stdout + stderr
};

Result RunSagitta(const std::string& args) {
  const std::string cmd = std::string(SAGITTA_EXE) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(Cli, HelpAndVersionExitZero) {
  Result h = RunSagitta("--help");
  EXPECT_EQ(h.code, 0);
  for (const char* sub : {"synth", "calibrate", "track", "kinematics", "dynamics", "run"}) {
    EXPECT_THAT(h.output, HasSubstr(sub));
    EXPECT_EQ(RunSagitta(std::string(sub) + " --help").code, 0) << sub;
  }
  Result v = RunSagitta("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_THAT(v.output, HasSubstr("sagitta 0."));
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(RunSagitta("").code, 2);
  EXPECT_EQ(RunSagitta("no-such-command").code, 2);
  EXPECT_EQ(RunSagitta("--no-such-flag").code, 2);
}

}  // namespace
