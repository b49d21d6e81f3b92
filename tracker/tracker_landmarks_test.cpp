// Marker subsets (`--landmarks`) and extra markers on the body (issue 10 item 4; docs/tracker.md
// "Marker subsets"). Clips rendered in the test by `sagitta synth` (3 s, 720p25, both directions;
// `--landmarks` draws only the subset, `--extra-markers` adds a pelvis ASIS, a mid-thigh and a
// mid-shank marker that no truth file has), tracked by TrackVideo with the same subset, scored
// against truth_px.csv by the one scoring helper (tracker/track_score.h) with issue 10's bars:
// 0 label swaps, 0 marker-frames `tracked` more than 3 px from truth, >= 98 % of the visible
// marker-frames tracked, RMS <= 0.3 px. The seeds here were not used to choose any constant
// (those were chosen on seeds 1-8 of the same clips, docs/tracker.md).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "tracker/acquisition.h"
#include "tracker/track_score.h"
#include "tracker/tracker.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

constexpr const char* kFive = "trochanter,condyle,malleolus,heel,metatarsal";
constexpr const char* kFour = "trochanter,condyle,malleolus,metatarsal";
constexpr const char* kSix = "shoulder,trochanter,condyle,malleolus,heel,metatarsal";

TEST(LandmarkSet, ParsesInBodyOrder) {
  const LandmarkSet four = ParseLandmarkSet("metatarsal,trochanter, malleolus,condyle");
  EXPECT_EQ(LandmarkSetText(four), kFour);
  EXPECT_EQ(LandmarkCount(four), 4);
  EXPECT_EQ(LandmarkSetText(ParseLandmarkSet(kFive)), kFive);
  EXPECT_EQ(ParseLandmarkSet(kSix), kAllLandmarkSet);
  EXPECT_EQ(LandmarkSetText(ParseLandmarkSet("shoulder,trochanter,condyle")), "shoulder,trochanter,condyle");
}

// Each rejected set: InputError naming the option and the value, and why.
void ExpectRejected(const std::string& text, const std::string& why) {
  try {
    ParseLandmarkSet(text);
    ADD_FAILURE() << text << " accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("option --landmarks = " + text + ":"), std::string::npos) << m;
    EXPECT_NE(m.find(why), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(LandmarkSet, RejectsSetsThatCannotBeLabelled) {
  ExpectRejected("trochanter,condyle", "at least 3 landmarks");
  ExpectRejected("trochanter,knee,malleolus", "unknown landmark 'knee'");
  ExpectRejected("trochanter,condyle,condyle", "'condyle' given twice");
  ExpectRejected("", "unknown landmark ''");
  ExpectRejected("malleolus,heel,metatarsal", "at least two of shoulder");
  ExpectRejected("shoulder,condyle,malleolus", "not connected by body-model segments (shoulder apart from condyle,malleolus");
  ExpectRejected("trochanter,condyle,heel", "(trochanter,condyle apart from heel");
  // Synth draws any non-empty subset.
  EXPECT_EQ(LandmarkCount(ParseLandmarkSet("heel", "--landmarks", false)), 1);
  TrackOptions o;
  o.landmarks = LandmarkSet{true, false, false, true, true, true};
  EXPECT_THROW(o.Check(), InputError);
}

// A stick body in the image (y down), walking left to right: trochanter 340, condyle 425,
// malleolus 530 px down; heel behind and metatarsal ahead of the ankle.
std::vector<Blob> Body(const LandmarkSet& set, bool extras) {
  const std::array<cv::Point2d, kNumLandmarks> p = {
      {{140, 215}, {150, 340}, {172, 425}, {205, 530}, {195, 550}, {240, 545}}};
  std::vector<Blob> out;
  auto add = [&](cv::Point2d c) {
    Blob b;
    b.center = c;
    b.area_px = 32;
    b.radius_px = 3.2;
    b.contrast = 200;
    out.push_back(b);
  };
  for (int i = 0; i < kNumLandmarks; ++i)
    if (set[i]) add(p[i]);
  if (extras) {
    add(0.5 * (p[1] + p[2]));  // mid-thigh
    add(0.5 * (p[2] + p[3]));  // mid-shank
  }
  return out;
}

TEST(LandmarkSet, LabelsSubsetsInBodyOrder) {
  const AcquisitionThresholds th;
  for (const char* text : {kSix, kFive, kFour}) {
    const LandmarkSet set = ParseLandmarkSet(text);
    const std::vector<Blob> b = Body(set, false);
    const auto l = LabelSet(b, set, false, th);
    ASSERT_TRUE(l.has_value()) << text;
    int k = 0;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (!set[i]) {
        EXPECT_EQ((*l)[i], -1) << text << " " << i;
        continue;
      }
      EXPECT_EQ((*l)[i], k++) << text << " " << LandmarkName(kAllLandmarks[i]);
    }
    // Mid-thigh and mid-shank markers also fit as a half-size body; the full one is taken.
    const std::vector<Blob> bx = Body(set, true);
    const auto lx = LabelBody(bx, set, false, th);
    ASSERT_TRUE(lx.has_value()) << text;
    k = 0;
    for (int i = 0; i < kNumLandmarks; ++i)
      if (set[i]) {
        EXPECT_EQ((*lx)[i], k++) << text << " with extras: " << LandmarkName(kAllLandmarks[i]);
      }
  }
}

struct Case {
  const char* name;
  const char* landmarks;  // as given to synth and track
  bool extras;
  int seed;
  bool rtl;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

fs::path Render(const Case& c) {
  const fs::path dir = fs::path(SAGITTA_BINARY_DIR) / "testdata" / "landmarks" / c.name;
  const std::string cmd = std::string(SAGITTA_EXE) + " synth --force --no-calib --duration 3 --seed " +
                          std::to_string(c.seed) + " --direction " + (c.rtl ? "rtl" : "ltr") +
                          (std::string(c.landmarks) == kSix ? "" : std::string(" --landmarks ") + c.landmarks) +
                          (c.extras ? " --extra-markers" : "") + " --out " + dir.string() + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd;
  return dir;
}

class MarkerSubset : public ::testing::TestWithParam<Case> {};

TEST_P(MarkerSubset, MeetsTheTrackingBars) {
  const Case& c = GetParam();
  const fs::path dir = Render(c);
  ASSERT_TRUE(fs::exists(dir / "synth.json"));
  TrackOptions opt;
  opt.sampling.native = true;
  opt.landmarks = ParseLandmarkSet(c.landmarks);
  const TrackResult res = TrackVideo(dir / "clip.mp4", opt);
  WriteTrackOutputs(dir / "track", res, opt);
  const TrackScore s = ScoreTrackFiles(dir / "track" / "landmarks_px.csv", dir / "truth_px.csv");
  std::printf("[ figures  ] %s: RMS %.3f px, max %.3f px, tracked %d/%d = %.2f %%, swaps %d, wrong-but-tracked %d, "
              "hidden tracked %d, unlabelled markers %d, verdict %s\n",
              c.name, s.rms_px, s.max_px, s.tracked, s.visible, 100 * s.tracked_fraction, s.swapped, s.wrong_tracked,
              s.hidden_tracked, res.passes.empty() ? -1 : res.passes[0].unlabelled_markers,
              TrackVerdictName(res.verdict));
  EXPECT_EQ(s.swapped, 0);
  EXPECT_EQ(s.wrong_tracked, 0);
  EXPECT_GE(s.tracked_fraction, 0.98);
  EXPECT_LE(s.rms_px, 0.3);
  EXPECT_EQ(res.right_to_left, c.rtl);
  EXPECT_TRUE(s.missing_landmarks.empty());
  // Only the subset's columns, in body order; track.json names the set.
  const TimeSeries t = ReadTimeSeriesCsv(dir / "track" / "landmarks_px.csv");
  const LandmarkSet set = ParseLandmarkSet(c.landmarks);
  for (int i = 0; i < kNumLandmarks; ++i) {
    const std::string n(LandmarkName(kAllLandmarks[i]));
    for (const std::string& col : {n + "_x_px", n + "_y_px", n + "_status", n + "_confidence"})
      EXPECT_EQ(t.Has(col), set[i]) << col;
  }
  EXPECT_EQ(t.ColumnNames().size(), 4u * LandmarkCount(set));
  std::ifstream in(dir / "track" / "track.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::string listed;
  for (const auto& n : j["landmark_set"]) listed += (listed.empty() ? "" : ",") + n.get<std::string>();
  EXPECT_EQ(listed, c.landmarks);
  EXPECT_EQ(j["landmarks"].size(), static_cast<size_t>(LandmarkCount(set)));
  // Extra markers in view at labelling are followed as unlabelled (never output).
  ASSERT_FALSE(res.passes.empty());
  if (c.extras) {
    EXPECT_GE(res.passes[0].unlabelled_markers, 1);
  }
}

// A clip without a shoulder marker tracked as a new user would, asking for the default six: the
// six cannot all be found (or a highlight taken for the shoulder is lost at once), so the other
// five are tracked, to the same bars, and the result says the shoulder was not found.
TEST(MarkerSubset, DefaultSixOnAClipWithoutShoulderTracksTheOtherFive) {
  for (const Case& c : {Case{"five_seed11_ltr_as_six", kFive, false, 11, false},
                        Case{"five_seed12_rtl_as_six", kFive, false, 12, true}}) {
    const fs::path dir = Render(c);
    TrackOptions opt;
    opt.sampling.native = true;
    const TrackResult res = TrackVideo(dir / "clip.mp4", opt);
    const int sh = LandmarkIndex(Landmark::kShoulder);
    EXPECT_TRUE(res.landmarks_not_found[sh]) << c.name;
    EXPECT_EQ(LandmarkSetText(res.landmarks), kFive) << c.name;
    EXPECT_NE(res.verdict, TrackVerdict::kOk) << c.name;
    ASSERT_FALSE(res.verdict_reasons.empty());
    EXPECT_EQ(res.verdict_reasons.front(), kShoulderNotFound);
    WriteTrackOutputs(dir / "track", res, opt);
    const TrackScore s = ScoreTrackFiles(dir / "track" / "landmarks_px.csv", dir / "truth_px.csv");
    std::printf("[ figures  ] %s: RMS %.3f px, tracked %.2f %%, swaps %d, wrong-but-tracked %d\n", c.name, s.rms_px,
                100 * s.tracked_fraction, s.swapped, s.wrong_tracked);
    EXPECT_EQ(s.swapped, 0) << c.name;
    EXPECT_EQ(s.wrong_tracked, 0) << c.name;
    EXPECT_GE(s.tracked_fraction, 0.98) << c.name;
    EXPECT_LE(s.rms_px, 0.3) << c.name;
    EXPECT_EQ(res.right_to_left, c.rtl) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Landmarks, MarkerSubset,
    ::testing::Values(Case{"five_seed11_ltr", kFive, false, 11, false}, Case{"five_seed12_rtl", kFive, false, 12, true},
                      Case{"four_seed13_ltr", kFour, false, 13, false}, Case{"four_seed14_rtl", kFour, false, 14, true},
                      Case{"six_extras_seed15_ltr", kSix, true, 15, false},
                      Case{"six_extras_seed16_rtl", kSix, true, 16, true},
                      Case{"four_extras_seed17_ltr", kFour, true, 17, false}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace sagitta
