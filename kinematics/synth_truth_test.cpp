// The kinematics stage on the synth fixture's exact marker truth (build/testdata/synth_default:
// truth_m.csv = skin markers in lab metres, subject.yml), judged against the fixture's BONE truth
// (truth_bone_angles.csv, truth_bone_m.csv: a rigid skeleton; the markers are the bones plus a
// few mm of skin artefact, docs/synth.md). Issue 5's bars: hip, knee and ankle angle RMS <= 1.0 deg
// against the truth; fitted segment lengths within 3 mm of the truth's median marker distances.
// The consistent fit (default) must be at least as close to the bones as the filtered markers.
// The full synth -> track -> kinematics chain is pipeline/pipeline_test.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "core/subject.h"
#include "kinematics/kinematics.h"

namespace sagitta {
namespace {

const std::filesystem::path kDir = std::filesystem::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default";
constexpr double kDeg = 180.0 / std::numbers::pi;

double Rms(const std::vector<double>& a, const std::vector<double>& b) {
  double ss = 0;
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      ss += (a[i] - b[i]) * (a[i] - b[i]);
      ++n;
    }
  }
  return n ? std::sqrt(ss / n) : NAN;
}

std::vector<double> Deg(const std::vector<double>& v) {
  std::vector<double> d(v);
  for (double& x : d) x *= kDeg;
  return d;
}

double MedianDistance(const LandmarkTable& t, Landmark a, Landmark b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double v = std::hypot(t.x[LandmarkIndex(a)][i] - t.x[LandmarkIndex(b)][i],
                                t.y[LandmarkIndex(a)][i] - t.y[LandmarkIndex(b)][i]);
    if (std::isfinite(v)) d.push_back(v);
  }
  std::sort(d.begin(), d.end());
  return d.empty() ? NAN : d[d.size() / 2];
}

std::map<std::string, double> TruthLengths(const LandmarkTable& t) {
  return {{"hat_m", MedianDistance(t, Landmark::kTrochanter, Landmark::kShoulder)},
          {"thigh_m", MedianDistance(t, Landmark::kTrochanter, Landmark::kCondyle)},
          {"leg_m", MedianDistance(t, Landmark::kCondyle, Landmark::kMalleolus)},
          {"heel_m", MedianDistance(t, Landmark::kMalleolus, Landmark::kHeel)},
          {"metatarsal_m", MedianDistance(t, Landmark::kMalleolus, Landmark::kMetatarsal)}};
}

const char* const kJoints[] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};
const char* const kSegments[] = {"hat", "thigh", "leg", "foot"};

struct Errors {
  std::map<std::string, double> bone, marker;  // RMS deg per joint / segment
};

class SynthTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kDir / "truth_bone_angles.csv")) {
      GTEST_SKIP() << "no synth_default fixture with bone truth at " << kDir;
    }
    truth_ = ReadLandmarkCsv(kDir / "truth_m.csv");
    bone_ = ReadLandmarkCsv(kDir / "truth_bone_m.csv");
    subject_ = ReadSubjectYaml(kDir / "subject.yml");
    CsvReadOptions co;
    co.require_frame = true;
    marker_angles_ = ReadTimeSeriesCsv(kDir / "truth_angles.csv", co);
    bone_angles_ = ReadTimeSeriesCsv(kDir / "truth_bone_angles.csv", co);
  }
  Errors Compare(const KinematicsResult& r, const char* label) const {
    Errors e;
    EXPECT_EQ(bone_angles_.rows(), r.time_s.size());
    std::printf("%s (%s)\n", label, r.consistent_fit_note.c_str());
    for (const char* j : kJoints) {
      const auto est = Deg(r.joint_angles_rad.at(j));
      e.bone[j] = Rms(est, bone_angles_.Column(std::string(j) + "_deg"));
      e.marker[j] = Rms(est, marker_angles_.Column(std::string(j) + "_deg"));
      std::printf("  %-20s RMS %.3f deg vs bone truth, %.3f deg vs marker-line truth\n", j, e.bone[j], e.marker[j]);
    }
    for (const char* s : kSegments) {
      const auto est = Deg(r.segments.at(s).angle_rad);
      e.bone[s] = Rms(est, bone_angles_.Column(std::string(s) + "_angle_deg"));
      e.marker[s] = Rms(est, marker_angles_.Column(std::string(s) + "_angle_deg"));
      std::printf("  %-20s RMS %.3f deg vs bone truth, %.3f deg vs marker-line truth\n", s, e.bone[s], e.marker[s]);
    }
    return e;
  }
  LandmarkTable truth_, bone_;
  Subject subject_;
  TimeSeries marker_angles_, bone_angles_;
};

// The default (consistent fit applied) against the bone truth, and the filtered markers alone
// (fit off) as the reference it must match or beat.
TEST_F(SynthTruth, ConsistentFitAnglesWithinOneDegreeOfBonesAndNoWorseThanMarkers) {
  const KinematicsOptions fitted;  // default: the fit is applied
  ASSERT_TRUE(fitted.consistent_fit);
  const KinematicsResult rf = ComputeKinematics(truth_, subject_, fitted);
  ASSERT_TRUE(rf.consistent_fitted) << rf.consistent_fit_note;
  KinematicsOptions plain;
  plain.consistent_fit = false;
  const KinematicsResult rp = ComputeKinematics(truth_, subject_, plain);
  ASSERT_FALSE(rp.consistent_fitted);
  const Errors ef = Compare(rf, "fit applied (default)");
  const Errors ep = Compare(rp, "filtered markers (fit off)");
  for (const char* j : kJoints) {
    EXPECT_LE(ef.bone.at(j), 1.0) << j;  // issue 5's bar, against the bones
    EXPECT_LE(ep.bone.at(j), 1.0) << j;
    // At least as good as the markers: skin artefact that a rigid model cannot absorb may move
    // an angle either way, so allow 0.05 deg (5 % of the bar).
    EXPECT_LE(ef.bone.at(j), ep.bone.at(j) + 0.05) << j;
  }
  for (const char* s : kSegments) EXPECT_LE(ef.bone.at(s), 1.0) << s;
}

TEST_F(SynthTruth, FittedLengthsMatchTruthMarkerMediansAndBones) {
  const KinematicsResult r = ComputeKinematics(truth_, subject_, KinematicsOptions{});
  ASSERT_TRUE(r.fit_ran) << r.consistent_fit_note;
  const auto markers = TruthLengths(truth_);
  const auto bones = TruthLengths(bone_);  // constant over the clip: the skeleton's lengths
  for (const auto& [name, len] : markers) {
    const double fit = r.fitted_lengths_m.at(name);
    std::printf("  fitted %-13s %.4f m; truth marker median %.4f m (%+.2f mm); bone %.4f m (%+.2f mm)\n",
                name.c_str(), fit, len, 1e3 * (fit - len), bones.at(name), 1e3 * (fit - bones.at(name)));
    EXPECT_NEAR(fit, len, 0.003) << name;           // issue 5's bar
    EXPECT_NEAR(fit, bones.at(name), 0.003) << name;  // and the same against the bones
  }
  std::printf("  fit residual RMS %.2f mm\n", 1e3 * r.fit_residual_rms_m);
  // Applied: every output length is the fitted constant in every frame.
  for (std::size_t i = 0; i < r.landmarks_m.rows(); ++i) {
    const double d = std::hypot(r.landmarks_m.x[LandmarkIndex(Landmark::kCondyle)][i] -
                                    r.landmarks_m.x[LandmarkIndex(Landmark::kMalleolus)][i],
                                r.landmarks_m.y[LandmarkIndex(Landmark::kCondyle)][i] -
                                    r.landmarks_m.y[LandmarkIndex(Landmark::kMalleolus)][i]);
    ASSERT_NEAR(d, r.fitted_lengths_m.at("leg_m"), 1e-9) << "frame " << i;
  }
}

// Only the near leg is tracked (the tracker's six landmarks): the model is ½HAT + one leg, as in
// the method paper, and the result says so with the absent segments and why.
TEST_F(SynthTruth, NearLegOnlyModelIsReported) {
  const KinematicsResult r = ComputeKinematics(truth_, subject_, KinematicsOptions{});
  EXPECT_NE(r.biomodel.find("4 segments"), std::string::npos) << r.biomodel;
  EXPECT_NE(r.biomodel.find("far leg not tracked"), std::string::npos) << r.biomodel;
  EXPECT_EQ(r.biomodel_segments, (std::vector<std::string>{"hat", "thigh", "leg", "foot"}));
  ASSERT_EQ(r.biomodel_absent.size(), 3u);
  std::vector<std::string> absent;
  for (const auto& a : r.biomodel_absent) {
    absent.push_back(a.name);
    EXPECT_NE(a.reason.find("not tracked"), std::string::npos) << a.reason;
  }
  EXPECT_EQ(absent, (std::vector<std::string>{"far_thigh", "far_leg", "far_foot"}));
  std::printf("  biomodel: %s\n", r.biomodel.c_str());
}

}  // namespace
}  // namespace sagitta
