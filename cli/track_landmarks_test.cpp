// `--landmarks` end to end (issue 10 item 4): a clip with the four joint-centre markers only
// (trochanter, condyle, malleolus, metatarsal; `sagitta synth --landmarks`) tracked with
// `sagitta track --landmarks`, its landmarks_px.csv (those four landmarks' columns only) read by
// `sagitta kinematics` with a partial-chain subject file (thigh, leg, foot named by their end
// landmarks, docs/formats.md): exit 0, knee angles against the synth truth, the hip angle absent
// (no trunk marker); and sets that cannot be labelled are one-line bad-input errors.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/test_util.h"
#include "core/csv.h"

namespace sagitta {
namespace {

namespace fs = std::filesystem;
using testing::RunSagitta;

fs::path Scratch(const std::string& name) { return testing::ScratchDir("landmarks_cli_test", name); }

TEST(LandmarksCli, SetsThatCannotBeLabelledAreBadInput) {
  const fs::path d = Scratch("bad");
  const std::string clip = (testing::kSynthDefault / "clip.mp4").string();
  struct Bad {
    std::string args, expect;
  };
  for (const Bad& b : {Bad{"track " + clip + " --landmarks trochanter,condyle --out " + (d / "a").string(),
                           "option --landmarks = trochanter,condyle: cannot be labelled: at least 3 landmarks"},
                       Bad{"track " + clip + " --landmarks trochanter,knee,malleolus --out " + (d / "b").string(),
                           "option --landmarks = trochanter,knee,malleolus: unknown landmark 'knee'"},
                       Bad{"track " + clip + " --landmarks heel,heel,condyle --out " + (d / "c").string(),
                           "option --landmarks = heel,heel,condyle: landmark 'heel' given twice"},
                       Bad{"synth --landmarks hip --out " + (d / "d").string(), "option --landmarks = hip: unknown landmark"}}) {
    const auto r = RunSagitta(b.args);
    EXPECT_EQ(r.code, 3) << b.args << "\n" << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << r.output;
    EXPECT_EQ(testing::LineCount(r.output), 1) << r.output;
  }
  // Nothing written for the refused runs.
  for (const char* o : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(d / o)) << o;
}

TEST(LandmarksCli, FourJointCentresTrackedThenKinematicsOfThePartialChain) {
  const fs::path d = Scratch("four");
  const std::string four = "trochanter,condyle,malleolus,metatarsal";
  // The default camera (1280x720, default framing) is the sample clip's: its calibration from
  // `sagitta run` (fixture run_default) maps this clip's pixels too.
  const fs::path calib = testing::kRunDefault / "calibration" / "calib.yml";
  ASSERT_TRUE(fs::exists(calib));
  auto r = RunSagitta("synth --no-calib --duration 3 --seed 21 --landmarks " + four + " --out " + (d / "synth").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSagitta("track " + (d / "synth" / "clip.mp4").string() + " --landmarks " + four + " --calib " + calib.string() +
                 " --out " + (d / "track").string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  CsvReadOptions framed;
  framed.require_frame = true;
  const TimeSeries lm = ReadTimeSeriesCsv(d / "track" / "landmarks_px.csv", framed);
  EXPECT_EQ(lm.ColumnNames().size(), 16u);  // 4 landmarks x (x, y, status, confidence)
  EXPECT_FALSE(lm.Has("shoulder_x_px"));
  EXPECT_FALSE(lm.Has("heel_x_px"));
  const nlohmann::json tj = nlohmann::json::parse(std::ifstream(d / "track" / "track.json"));
  EXPECT_EQ(tj["options"]["landmarks"], four);

  const fs::path subject = d / "subject.yml";
  std::ofstream(subject) << "mass_kg: 56.7\n"
                            "height_m: 1.56\n"
                            "segments:\n"
                            "  thigh: {proximal: trochanter, distal: condyle}\n"
                            "  leg: {proximal: condyle, distal: malleolus}\n"
                            "  foot: {proximal: malleolus, distal: metatarsal}\n";
  r = RunSagitta("kinematics " + (d / "track" / "landmarks_px.csv").string() + " --calib " + calib.string() +
                 " --subject " + subject.string() + " --out " + (d / "kin").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const TimeSeries a = ReadTimeSeriesCsv(d / "kin" / "angles.csv", framed);
  const TimeSeries truth = ReadTimeSeriesCsv(d / "synth" / "truth_angles.csv", framed);
  ASSERT_TRUE(a.Has("knee_flexion_deg"));
  ASSERT_TRUE(a.Has("ankle_dorsiflexion_deg"));
  // The knee (thigh and leg lines, the same landmarks as the truth's) against the synth truth;
  // the ankle is defined on malleolus -> metatarsal here, not the truth's heel -> metatarsal
  // foot line: finite only. No trunk marker: no hip angle.
  double sum2 = 0;
  int n = 0, ankle = 0;
  for (size_t k = 0; k < a.rows(); ++k) {
    const long long f = a.frame()[k];
    if (f < 0 || f >= static_cast<long long>(truth.rows()) || truth.frame()[f] != f) continue;
    const double knee = a.Column("knee_flexion_deg")[k];
    if (std::isfinite(knee)) {
      sum2 += std::pow(knee - truth.Column("knee_flexion_deg")[f], 2);
      ++n;
    }
    ankle += std::isfinite(a.Column("ankle_dorsiflexion_deg")[k]);
    if (a.Has("hip_flexion_deg")) {
      EXPECT_TRUE(std::isnan(a.Column("hip_flexion_deg")[k])) << f;
    }
  }
  const double rms = n ? std::sqrt(sum2 / n) : 1e9;
  std::printf("[ figures  ] four joint centres: %d frames with a knee angle of %zu, knee RMS vs truth %.2f deg, "
              "%d frames with an ankle angle\n",
              n, a.rows(), rms, ankle);
  EXPECT_GE(n, static_cast<int>(0.9 * a.rows()));
  EXPECT_GE(ankle, static_cast<int>(0.9 * a.rows()));
  EXPECT_LE(rms, 1.5);  // measured 0.51 deg (18 Dec 2026)
}

}  // namespace
}  // namespace sagitta
