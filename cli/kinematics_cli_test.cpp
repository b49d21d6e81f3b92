// `sagitta kinematics` end to end: Winter's Table A.1 with a column map, the files and their
// columns, and bad input (exit 3 with one line naming the problem).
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

const std::string kA1 = std::string(SAGITTA_TESTDATA_DIR) + "/winter/winter_A1_raw_coordinates_cm.flat.csv";
const std::string kMap = "ribcage=shoulder,hip=trochanter,knee=condyle,ankle=malleolus,met5=metatarsal";

fs::path Scratch(const std::string& name) { return testing::ScratchDir("kinematics_cli_test", name); }

fs::path WriteSubject(const fs::path& dir) {
  const fs::path p = dir / "subject.yml";
  std::ofstream(p) << "mass_kg: 56.7\n"
                      "segments:\n"
                      "  hat: {proximal: shoulder, distal: trochanter, com_from_proximal_m: -0.0355}\n";
  return p;
}

TEST(KinematicsCli, WinterTableA1WithColumnMap) {
  const fs::path d = Scratch("winter");
  const fs::path out = d / "out";
  const auto r = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                            " --anthropometry winter_appendix_a --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"landmarks_m.csv", "segments.csv", "angles.csv", "cycles.csv", "residuals.csv", "kinematics.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  CsvReadOptions o;
  o.require_frame = true;
  const TimeSeries a = ReadTimeSeriesCsv(out / "angles.csv", o);
  ASSERT_EQ(a.rows(), 106u);
  const std::vector<std::string> cols = a.ColumnNames();
  ASSERT_GE(cols.size(), 7u);
  EXPECT_EQ(cols[0], "hip_flexion_deg");
  EXPECT_EQ(cols[1], "knee_flexion_deg");
  EXPECT_EQ(cols[2], "ankle_dorsiflexion_deg");
  EXPECT_TRUE(a.Has("thigh_angle_deg"));
  EXPECT_DOUBLE_EQ(a.time_s()[1], 0.014);  // the input's own times
  const TimeSeries s = ReadTimeSeriesCsv(out / "segments.csv", o);
  for (const char* c : {"foot_com_ax_mps2", "hat_alpha_radps2", "leg_omega_radps", "thigh_com_y_m"}) {
    EXPECT_TRUE(s.Has(c)) << c;
  }
  std::ifstream js(out / "kinematics.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["walking_direction"], "left_to_right");
  EXPECT_EQ(j["model"]["hat"]["com_from_proximal_m"].get<double>(), -0.0355);
  EXPECT_NEAR(j["model"]["thigh"]["mass_kg"].get<double>(), 5.67, 1e-9);
  EXPECT_TRUE(j["filters"].contains("heel_y_m"));
  EXPECT_TRUE(j["missing_segments"].empty());
}

TEST(KinematicsCli, MissingLandmarkIsReported) {
  const fs::path d = Scratch("missing");
  // Without the rib-cage -> shoulder entry the ½HAT has no shoulder: reported, not invented.
  const auto r = RunSagitta("kinematics " + kA1 + " --map hip=trochanter,knee=condyle,ankle=malleolus,met5=metatarsal" +
                            " --subject " + WriteSubject(d).string() + " --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("missing: hat"), std::string::npos) << r.output;
  std::ifstream js(d / "out" / "kinematics.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  ASSERT_EQ(j["missing_segments"].size(), 1u);
  EXPECT_EQ(j["missing_segments"][0]["segment"], "hat");
}

TEST(KinematicsCli, BadInputExitsThreeWithOneLine) {
  const fs::path d = Scratch("bad");
  const std::string subj = WriteSubject(d).string();
  struct Case {
    std::string args, expect;
  };
  // px landmarks without --calib.
  const fs::path px = d / "px.csv";
  std::ofstream(px) << "frame,time_s,heel_x_px,heel_y_px\n0,0,1,2\n1,0.04,2,3\n2,0.08,3,4\n3,0.12,4,5\n";
  const fs::path none = d / "none.csv";
  std::ofstream(none) << "frame,time_s,elbow_x_m,elbow_y_m\n0,0,1,2\n1,0.04,2,3\n";
  const std::vector<Case> cases = {
      {"kinematics " + px.string() + " --subject " + subj + " --out " + (d / "o1").string(), "--calib"},
      {"kinematics " + kA1 + " --map ribcage=elbow --subject " + subj + " --out " + (d / "o2").string(), "elbow"},
      {"kinematics " + kA1 + " --map " + kMap + " --cutoff 40 --subject " + subj + " --out " + (d / "o3").string(),
       "Nyquist"},
      {"kinematics " + kA1 + " --map " + kMap + " --anthropometry dempster --subject " + subj + " --out " +
           (d / "o4").string(),
       "anthropometry"},
      {"kinematics " + none.string() + " --subject " + subj + " --out " + (d / "o5").string(), "no landmark columns"},
  };
  for (const Case& c : cases) {
    const auto r = RunSagitta(c.args);
    EXPECT_EQ(r.code, 3) << c.args << "\n" << r.output;
    EXPECT_EQ(testing::LineCount(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "o3" / "kinematics.json"));  // no half-written output
  // Missing required option: usage error.
  EXPECT_EQ(RunSagitta("kinematics " + kA1 + " --out " + (d / "o6").string()).code, 2);
}

// Winter's own processing through the executable (--cutoff 6 --cutoff-per-pass --derivatives
// central_difference --no-fit): the thigh and leg CM accelerations reproduce Table A.3 inside the
// trial (frames 16-91, away from the ends where Winter had data beyond it) to his print rounding
// (0.1 m/s^2 steps); the corrected 6 Hz design with spline derivatives is ~0.7 m/s^2 RMS off there.
// kinematics.json records the processing.
TEST(KinematicsCli, WintersProcessingReproducesTableA3Accelerations) {
  const fs::path d = Scratch("winter_processing");
  const fs::path out = d / "out";
  const auto r = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                            " --cutoff 6 --cutoff-per-pass --derivatives central_difference --no-fit --out " +
                            out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j;
  std::ifstream(out / "kinematics.json") >> j;
  EXPECT_EQ(j["processing"]["derivative_method"], "central_difference");
  EXPECT_EQ(j["processing"]["double_pass_correction"], false);
  CsvReadOptions o;
  o.require_frame = true;
  const TimeSeries seg = ReadTimeSeriesCsv(out / "segments.csv", o);
  CsvReadOptions wo;
  wo.text_suffixes = {"state"};
  const TimeSeries a3 = ReadTimeSeriesCsv(
      std::string(SAGITTA_TESTDATA_DIR) + "/winter/winter_A3_segment_linear_angular_kinematics.flat.csv", wo);
  ASSERT_EQ(seg.rows(), a3.rows());
  for (const char* c : {"thigh_com_ax_mps2", "thigh_com_ay_mps2", "leg_com_ax_mps2", "leg_com_ay_mps2"}) {
    const std::vector<double> got = seg.Column(c), want = a3.Column(c);
    double ss = 0;
    for (std::size_t i = 15; i < 91; ++i) ss += (got[i] - want[i]) * (got[i] - want[i]);
    EXPECT_LE(std::sqrt(ss / 76), 0.15) << c;
  }
  const auto bad = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                              " --derivatives finite --out " + (d / "bad").string());
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_EQ(testing::LineCount(bad.output), 1) << bad.output;
  EXPECT_NE(bad.output.find("--derivatives"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(d / "bad" / "kinematics.json"));
}

// `--preset winter` is the flags above in one (issue 12 item 5): the same A.3 accelerations, the
// processing recorded (per-pass 6 Hz, central differences, no fit applied, Winter's appendix
// anthropometry: leg 0.047 M), the force filter spec the dynamics will apply; an explicit option
// overrides the preset. Winter's skin markers slide (leg 0.39-0.43 m): the rigidity warning is
// on stderr and in kinematics.json.
TEST(KinematicsCli, PresetWinterIsWintersProcessingInOneFlag) {
  const fs::path d = Scratch("preset_winter");
  const fs::path out = d / "out";
  const auto r = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                            " --preset winter --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j;
  std::ifstream(out / "kinematics.json") >> j;
  EXPECT_EQ(j["processing"]["derivative_method"], "central_difference");
  EXPECT_EQ(j["processing"]["double_pass_correction"], false);
  EXPECT_EQ(j["processing"]["force_filter"]["double_pass_correction"], false);
  EXPECT_EQ(j["processing"]["force_filter"]["cutoff_hz"], 6.0);
  EXPECT_EQ(j["consistent_fit"]["applied"], false);
  EXPECT_NEAR(j["model"]["leg"]["mass_kg"].get<double>(), 0.047 * 56.7, 1e-9);
  EXPECT_FALSE(j["warnings"].empty());
  EXPECT_NE(r.output.find("warning: kinematics:"), std::string::npos) << r.output;
  CsvReadOptions o;
  o.require_frame = true;
  const TimeSeries seg = ReadTimeSeriesCsv(out / "segments.csv", o);
  CsvReadOptions wo;
  wo.text_suffixes = {"state"};
  const TimeSeries a3 = ReadTimeSeriesCsv(
      std::string(SAGITTA_TESTDATA_DIR) + "/winter/winter_A3_segment_linear_angular_kinematics.flat.csv", wo);
  for (const char* c : {"thigh_com_ax_mps2", "thigh_com_ay_mps2", "leg_com_ax_mps2", "leg_com_ay_mps2"}) {
    const std::vector<double> got = seg.Column(c), want = a3.Column(c);
    double ss = 0;
    for (std::size_t i = 15; i < 91; ++i) ss += (got[i] - want[i]) * (got[i] - want[i]);
    EXPECT_LE(std::sqrt(ss / 76), 0.15) << c;
  }
  const fs::path out2 = d / "out2";
  const auto r2 = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                             " --preset winter --cutoff 5 --out " + out2.string());
  ASSERT_EQ(r2.code, 0) << r2.output;
  nlohmann::json j2;
  std::ifstream(out2 / "kinematics.json") >> j2;
  EXPECT_EQ(j2["filters"]["heel_y_m"]["cutoff_hz"], 5.0);
  EXPECT_EQ(j2["processing"]["derivative_method"], "central_difference");
  const auto bad = RunSagitta("kinematics " + kA1 + " --map " + kMap + " --subject " + WriteSubject(d).string() +
                              " --preset dempster --out " + (d / "bad").string());
  EXPECT_EQ(bad.code, 3) << bad.output;
  EXPECT_NE(bad.output.find("--preset"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace sagitta
