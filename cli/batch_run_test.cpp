// `sagitta batch` end to end on the sample clip (fixture run_default for its calibration file):
// a manifest of four trials plus one whose video does not exist. The failing trial is reported
// and does not stop the others; a batch killed after its third completed trial and re-run runs
// only the remaining trial, and every output file equals an uninterrupted run's. A second re-run
// skips everything; a changed input re-runs that trial only. (~40 s: nine runs of the clip
// without overlays.)
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/test_util.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;
using ::sagitta::testing::RunSagitta;

const fs::path& kRun = ::sagitta::testing::kRunDefault;
const fs::path& kSynth = ::sagitta::testing::kSynthDefault;
std::string Bytes(const fs::path& p) { return ::sagitta::testing::FileBytes(p); }

// Every file under dir (relative path -> bytes), skipping the batch logs.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel.rfind("logs/", 0) == 0) continue;
    m[rel] = Bytes(e.path());
  }
  return m;
}

fs::path Manifest(const fs::path& dir, int trials, bool with_bad) {
  fs::create_directories(dir);
  fs::copy_file(kSynth / "subject.yml", dir / "subject.yml", fs::copy_options::overwrite_existing);
  std::ofstream m(dir / "manifest.csv");
  m << "trial_id,video,calib,subject,forces,options\n";
  for (int i = 1; i <= trials; ++i) {
    // Relative subject path (to the manifest), absolute others; a different option per trial.
    m << "T" << i << "," << (kSynth / "clip.mp4").string() << "," << (kRun / "calibration" / "calib.yml").string()
      << ",subject.yml," << (kSynth / "forces.csv").string() << ",--no-overlays --no-forward --max-cutoff "
      << 7 + i * 0.25 << "\n";
  }
  if (with_bad) m << "bad,/nonexistent/clip.mp4," << (kRun / "calibration" / "calib.yml").string() << ",subject.yml,,\n";
  return dir / "manifest.csv";
}

TEST(BatchRun, FailureIsolatedKillResumeIdenticalSkipUnchanged) {
  const fs::path root = fs::path(SAGITTA_BINARY_DIR) / "batch_run_test";
  fs::remove_all(root);
  const fs::path man = Manifest(root / "in", 4, true);

  // Uninterrupted, 2 jobs: the bad trial fails (exit 4), the four others complete.
  auto r = RunSagitta(Cat("batch ", man, " --out ", root / "a", " --jobs 2 --json"));
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("1 of 5 trials failed"));
  const std::string summary = Bytes(root / "a" / "summary.csv");
  EXPECT_THAT(summary, ::testing::HasSubstr("\nbad,failed,3,"));
  for (int i = 1; i <= 4; ++i) {
    EXPECT_THAT(summary, ::testing::HasSubstr(Cat("\nT", i, ",ok,")));
    EXPECT_TRUE(fs::exists(root / "a" / Cat("T", i) / "report.html"));
  }
  EXPECT_TRUE(fs::exists(root / "a" / "index.html"));
  EXPECT_TRUE(fs::exists(root / "a" / "group.html"));

  // Killed after the third completed trial (1 job), then re-run.
  const fs::path b = root / "b";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    const std::string out = b.string(), mf = man.string();
    const int fd = open("/dev/null", O_WRONLY);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(SAGITTA_EXE, SAGITTA_EXE, "batch", mf.c_str(), "--out", out.c_str(), "--jobs", "1", (char*)nullptr);
    _exit(127);
  }
  setpgid(pid, pid);
  auto completed = [&] {
    int n = 0;
    for (int i = 1; i <= 4; ++i) n += fs::exists(b / Cat("T", i) / "batch.json");
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (completed() < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(240)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(-pid, SIGKILL);  // the batch and the run it started
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_EQ(completed(), 3) << "the batch finished before it could be killed, or never got to 3";
  r = RunSagitta(Cat("batch ", man, " --out ", b, " --jobs 1 --json"));
  EXPECT_EQ(r.code, 4) << r.output;  // the bad trial again
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{'), r.output.rfind('}') - r.output.find('{') + 1));
  EXPECT_EQ(j["ran"].size(), 1u) << r.output;
  EXPECT_EQ(j["skipped"].size(), 3u) << r.output;
  const auto ta = Tree(root / "a"), tb = Tree(b);
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [rel, bytes] : ta) {
    const auto it = tb.find(rel);
    ASSERT_NE(it, tb.end()) << rel;
    EXPECT_TRUE(it->second == bytes) << rel << " differs between the uninterrupted and the resumed batch";
  }

  // Nothing changed: everything skipped. A changed subject: only the trials using it re-run.
  r = RunSagitta(Cat("batch ", man, " --out ", b, " --only T2 --json"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("\"skipped\": [\n    \"T2\"\n  ]"));
  std::ofstream(root / "in" / "subject.yml", std::ios::app) << "# edited\n";
  r = RunSagitta(Cat("batch ", man, " --out ", b, " --only T4 --json"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("\"ran\": [\n    \"T4\"\n  ]"));
}

}  // namespace
}  // namespace sagitta
