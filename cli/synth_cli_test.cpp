// `sagitta synth` end to end: option errors, determinism, the default fixture's size.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/test_util.h"

namespace {
namespace fs = std::filesystem;
using ::sagitta::testing::RunSagitta;
using ::testing::HasSubstr;

fs::path Scratch(const std::string& name) {
  const fs::path p = fs::path(SAGITTA_BINARY_DIR) / "test_scratch" / "synth_cli" / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SynthCli, BadOptionsExitThreeWithOneLine) {
  const fs::path out = Scratch("bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--fps 24", "fps"},           {"--width 0", "width"},        {"--duration 0", "duration"},
      {"--duration -1", "duration"}, {"--direction up", "direction"}, {"--marker-color 1,2", "marker-color"},
      {"--marker neon", "marker"},   {"--noise -1", "noise"},        {"--height 7", "height"},
      {"--skin-artefact big", "skin-artefact"}, {"--plate-force raw", "plate-force"}};
  for (const auto& [args, name] : cases) {
    const auto r = RunSagitta("synth --out " + out.string() + " " + args);
    EXPECT_EQ(r.code, 3) << args << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(name)) << args;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out / "synth.json")) << args;
  }
  EXPECT_EQ(RunSagitta("synth").code, 2);  // --out missing: usage error
}

TEST(SynthCli, SameSeedSameBytesOtherSeedOtherBytes) {
  const std::string common = " --width 640 --height 360 --duration 0.4 ";
  const fs::path a = Scratch("seed5a"), b = Scratch("seed5b"), c = Scratch("seed6");
  ASSERT_EQ(RunSagitta("synth --out " + a.string() + common + "--seed 5").code, 0);
  ASSERT_EQ(RunSagitta("synth --out " + b.string() + common + "--seed 5").code, 0);
  ASSERT_EQ(RunSagitta("synth --out " + c.string() + common + "--seed 6").code, 0);
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_EQ(Slurp(e.path()), Slurp(b / rel)) << rel << " differs between two runs with seed 5";
    ++compared;
  }
  EXPECT_EQ(compared, 14 + 15);  // 12 files (incl. truth_bone_m/_angles, truth_loads), scene.json, synth.json, 15 views
  for (const char* f : {"clip.mp4", "truth_px.csv", "calib/plane.png"}) {
    EXPECT_NE(Slurp(a / f), Slurp(c / f)) << f << " identical for seeds 5 and 6";
  }
}

TEST(SynthCli, DefaultFixtureIsSmallAndComplete) {
  const fs::path d = fs::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default";
  ASSERT_TRUE(fs::exists(d / "synth.json"));
  EXPECT_LE(fs::file_size(d / "clip.mp4"), 2u * 1024 * 1024);
  EXPECT_GT(fs::file_size(d / "clip.mp4"), 50u * 1024);
}

// --random-scene: a short capped scene renders, scene.json holds the drawn conditions (the same
// as --print-scene says), truth_px.csv the streak lengths; other scene options do not combine.
TEST(SynthCli, RandomSceneWritesItsConditions) {
  const fs::path out = Scratch("random7");
  const std::string caps = " --max-duration 0.5 --max-height 480 --max-lead-in 0";
  const auto printed = RunSagitta("synth --random-scene 7 --print-scene --out " + out.string() + caps);
  ASSERT_EQ(printed.code, 0) << printed.output;
  EXPECT_FALSE(fs::exists(out / "synth.json"));
  const auto r = RunSagitta("synth --random-scene 7 --out " + out.string() + caps);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string scene = Slurp(out / "scene.json");
  for (const char* key : {"\"random_scene_seed\": 7", "\"exposure_s\"", "\"diameter_mm\"", "\"lead_in_s\": 0",
                          "\"max_streak_px\"", "\"marker_diameter_px\"", "\"passer\"", "\"distractors\""}) {
    EXPECT_THAT(scene, HasSubstr(key));
  }
  // The printed conditions: the same draw, without the rendered clip's "derived" block.
  EXPECT_THAT(printed.output, HasSubstr("\"random_scene_seed\":7"));
  EXPECT_THAT(printed.output, ::testing::Not(HasSubstr("\"derived\"")));
  EXPECT_THAT(Slurp(out / "truth_px.csv"), HasSubstr("metatarsal_streak_px"));
  EXPECT_FALSE(fs::exists(out / "calib"));
  for (const char* other : {"--fps 50", "--seed 3", "--marker color", "--no-calib"}) {
    const auto bad = RunSagitta("synth --random-scene 7 --out " + out.string() + " " + other);
    EXPECT_EQ(bad.code, 3) << other << ": " << bad.output;
    EXPECT_THAT(bad.output, HasSubstr("--random-scene")) << other;
  }
  EXPECT_EQ(RunSagitta("synth --out " + out.string() + " --max-duration 3").code, 3);
  EXPECT_EQ(RunSagitta("synth --out " + out.string() + " --random-scene 0").code, 3);
}

TEST(SynthCli, HelpListsTheOptions) {
  const auto r = RunSagitta("synth --help");
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--width", "--height", "--fps", "--direction", "--marker", "--marker-color",
                           "--marker-size-mm", "--marker-size-px", "--noise", "--occlusion", "--no-occlusion",
                           "--duration", "--seed", "--skin-artefact", "--plate-force", "--random-scene", "--print-scene"}) {
    EXPECT_THAT(r.output, HasSubstr(flag));
  }
}


// --plate-force: the default keeps the plate force in the motion's band (synth/grf.h), so Winter's
// heel-strike transient (Rx +37.3 N at HCR, his Table A.5) is gone; as_measured keeps it.
TEST(SynthCli, PlateForceAsMeasuredKeepsWintersHeelStrikeTransient) {
  const std::string common = " --width 320 --height 240 --duration 4 --no-calib --seed 3 ";
  const fs::path band = Scratch("plate_band"), measured = Scratch("plate_measured");
  ASSERT_EQ(RunSagitta("synth --out " + band.string() + common).code, 0);
  ASSERT_EQ(RunSagitta("synth --out " + measured.string() + common + "--plate-force as_measured").code, 0);
  // The largest forward force over the first 20 ms of load (ltr: +x is forward).
  auto heel_strike_fx = [](const fs::path& csv) {
    std::istringstream in(Slurp(csv));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time_s,fx_N,fy_N,cop_x_m");
    int loaded = 0;
    double max_fx = -1e9;
    while (std::getline(in, line) && loaded < 20) {
      std::istringstream r(line);
      std::string t, fx, fy;
      std::getline(r, t, ',');
      std::getline(r, fx, ',');
      std::getline(r, fy, ',');
      if (std::stod(fy) <= 0.0 && loaded == 0) continue;
      ++loaded;
      max_fx = std::max(max_fx, std::stod(fx));
    }
    return max_fx;
  };
  EXPECT_NEAR(heel_strike_fx(measured / "forces.csv"), 37.3, 3.0);
  EXPECT_LT(heel_strike_fx(band / "forces.csv"), 10.0);
  EXPECT_THAT(Slurp(band / "synth.json"), HasSubstr("\"model\": \"motion_band:"));
  EXPECT_THAT(Slurp(measured / "synth.json"), HasSubstr("\"model\": \"as_measured:"));
}

// truth_loads.csv (issue 12 item 3): Newton-Euler on the rigid skeleton's bones and the synth
// forces. The synth walk is Winter's trial, so the bones' push-off ankle moment must match
// Winter's published Table A.5 peak (-89.7 N m, frame 60) -- a table, not our own output.
TEST(SynthCli, TruthLoadsFromTheBonesMatchWintersPushOffPeak) {
  const fs::path f = fs::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default" / "truth_loads.csv";
  ASSERT_TRUE(fs::exists(f));
  std::istringstream in(Slurp(f));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  std::vector<std::string> header;
  {
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  const auto col = std::find(header.begin(), header.end(), "ankle_moment_Nm") - header.begin();
  ASSERT_LT(col, static_cast<long>(header.size()));
  double min_moment = 0.0;
  int rows_with_moment = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream r(line);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    if (col < static_cast<long>(cells.size()) && !cells[col].empty()) {
      min_moment = std::min(min_moment, std::stod(cells[col]));
      ++rows_with_moment;
    }
  }
  EXPECT_GT(rows_with_moment, 10);
  EXPECT_NEAR(min_moment, -89.7, 0.05 * 89.7);
}

}  // namespace
