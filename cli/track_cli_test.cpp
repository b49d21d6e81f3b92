// `sagitta track`: exit codes, one-line messages and the output files, end to end.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/test_util.h"
#include "core/csv.h"
#include "core/io.h"

namespace {
namespace fs = std::filesystem;
using ::sagitta::testing::RunSagitta;
using ::testing::HasSubstr;

const fs::path kClip = fs::path(SAGITTA_BINARY_DIR) / "testdata/synth_default/clip.mp4";

fs::path Tmp(const std::string& name) { return fs::path(::testing::TempDir()) / name; }

// A clip drawn by ffmpeg's geq filter: `n` bright discs (radius 5 px) moving to the right.
fs::path DiscClip(const std::string& name, int n) {
  std::string expr = "60";
  for (int k = 0; k < n; ++k) {
    const std::string cx = "(60+80*T+" + std::to_string(10 * k) + ")";
    const std::string cy = std::to_string(40 + 50 * k);
    expr = "if(lt(hypot(X-" + cx + ",Y-" + cy + "),5),235," + expr + ")";
  }
  const fs::path out = Tmp(name);
  const std::string cmd = "ffmpeg -loglevel error -y -f lavfi -i color=c=black:s=320x240:r=25:d=2 "
                          "-vf \"geq=lum='" + expr + "':cb=128:cr=128\" -c:v mpeg4 -q:v 2 " +
                          out.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

TEST(TrackCli, TracksTheSampleClip) {
  const fs::path out = Tmp("track_cli_out");
  fs::remove_all(out);
  const auto r = RunSagitta("track " + kClip.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("landmarks_px.csv"));
  sagitta::CsvReadOptions ro;
  ro.require_frame = true;
  const sagitta::TimeSeries ts = sagitta::ReadTimeSeriesCsv(out / "landmarks_px.csv", ro);
  EXPECT_EQ(ts.rows(), 100u);  // 4 s at 25 Hz
  EXPECT_TRUE(ts.IsText("trochanter_status"));
  const nlohmann::json j = sagitta::ReadJsonFile(out / "track.json");
  EXPECT_EQ(j.at("frames"), 100);
  EXPECT_EQ(j.at("walking_direction"), "left_to_right");
  EXPECT_TRUE(j.at("landmarks").contains("metatarsal"));
  // Frame progress on stderr (not a terminal here: plain lines at each tenth of the 100 frames).
  EXPECT_THAT(r.progress, HasSubstr("sagitta track: [1/100] frames"));
  EXPECT_THAT(r.progress, HasSubstr("sagitta track: [50/100] frames"));
  EXPECT_THAT(r.progress, HasSubstr("sagitta track: [100/100] frames"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("frames (")));
  const auto quiet = RunSagitta("track " + kClip.string() + " --quiet --force --out " + out.string());
  ASSERT_EQ(quiet.code, 0) << quiet.output;
  EXPECT_EQ(quiet.progress, "");
  // --json: one JSON document on stdout, no progress, figures agreeing with track.json.
  const auto js = RunSagitta("track " + kClip.string() + " --json --force --out " + out.string());
  ASSERT_EQ(js.code, 0) << js.output;
  EXPECT_EQ(js.progress, "");
  const nlohmann::json summary = nlohmann::json::parse(js.output);
  const nlohmann::json tj = sagitta::ReadJsonFile(out / "track.json");
  EXPECT_EQ(summary.at("frames"), tj.at("frames"));
  EXPECT_EQ(summary.at("verdict"), tj.at("verdict"));
  EXPECT_EQ(summary.at("walking_direction"), "left_to_right");
  double mean = 0;
  for (const auto& [name, lm] : tj.at("landmarks").items()) mean += lm.at("tracked_percent").get<double>() / 6;
  EXPECT_NEAR(summary.at("tracked_percent").get<double>(), mean, 0.051);
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(TrackCli, UnreadableOrMissingFileIsBadInput) {
  const fs::path junk = Tmp("not_a_video.mp4");
  std::ofstream(junk) << "garbage, not a video\n";
  auto r = RunSagitta("track " + junk.string() + " --out " + Tmp("o1").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not_a_video.mp4: cannot open as a video"));
  // FFmpeg may log its own complaint; sagitta's message is one line.
  EXPECT_THAT(r.output, HasSubstr("sagitta: error: "));
  r = RunSagitta("track /no/such/clip.mp4 --out " + Tmp("o2").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_EQ(sagitta::testing::LineCount(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(Tmp("o2") / "landmarks_px.csv"));
}

TEST(TrackCli, ClipWithoutMarkersOrWithThreeMarkersFails) {
  auto r = RunSagitta("track " + DiscClip("none.mp4", 0).string() + " --out " + Tmp("o3").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no markers found"));
  EXPECT_EQ(sagitta::testing::LineCount(r.output), 1) << r.output;
  r = RunSagitta("track " + DiscClip("three.mp4", 3).string() + " --out " + Tmp("o4").string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_THAT(r.output, HasSubstr("found at most 3 moving markers"));
  EXPECT_EQ(sagitta::testing::LineCount(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(Tmp("o4") / "landmarks_px.csv"));
}

TEST(TrackCli, BadOptionsAreBadInput) {
  const std::string base = "track " + kClip.string() + " --out " + Tmp("o5").string();
  for (const char* bad : {" --rate fast", " --rate 100", " --marker blue", " --max-gap -1",
                          " --threshold 300", " --marker color --hsv-low 1,2"}) {
    const auto r = RunSagitta(base + bad);
    EXPECT_EQ(r.code, 3) << bad << ": " << r.output;
    EXPECT_EQ(sagitta::testing::LineCount(r.output), 1) << bad << ": " << r.output;
  }
  EXPECT_EQ(RunSagitta("track --out x").code, 2);  // VIDEO missing: usage error
}

}  // namespace
