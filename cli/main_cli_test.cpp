// The top-level command line: help, version, usage errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/test_util.h"

namespace {

using ::sagitta::testing::RunSagitta;
using ::testing::HasSubstr;

TEST(Cli, HelpAndVersionExitZero) {
  const auto h = RunSagitta("--help");
  EXPECT_EQ(h.code, 0);
  for (const char* sub : {"synth", "calibrate", "track", "kinematics", "dynamics", "run"}) {
    EXPECT_THAT(h.output, HasSubstr(sub));
    EXPECT_EQ(RunSagitta(std::string(sub) + " --help").code, 0) << sub;
  }
  const auto v = RunSagitta("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_THAT(v.output, HasSubstr("sagitta 0."));
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(RunSagitta("").code, 2);
  EXPECT_EQ(RunSagitta("no-such-command").code, 2);
  EXPECT_EQ(RunSagitta("--no-such-flag").code, 2);
}

}  // namespace
