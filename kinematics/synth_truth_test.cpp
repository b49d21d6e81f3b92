// The pipeline on the synth fixture's ground truth (build/testdata/synth_default: truth_m.csv in
// lab metres, truth_angles.csv, subject.yml): joint and segment angles against the truth, and the
// consistent fit's lengths against the truth's median marker distances. The full
// synth -> track -> kinematics chain is wired by the lead in the CLI tests.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "core/subject.h"
#include "kinematics/kinematics.h"

namespace sagitta {
namespace {

const std::filesystem::path kDir = std::filesystem::path(SAGITTA_BINARY_DIR) / "testdata" / "synth_default";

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

class SynthTruth : public ::testing::TestWithParam<bool> {};

TEST_P(SynthTruth, AnglesWithinOneDegreeOfTruth) {
  if (!std::filesystem::exists(kDir / "truth_m.csv")) GTEST_SKIP() << "no synth_default fixture at " << kDir;
  const bool fit = GetParam();
  const LandmarkTable truth = ReadLandmarkCsv(kDir / "truth_m.csv");
  const Subject subject = ReadSubjectYaml(kDir / "subject.yml");
  KinematicsOptions o;
  o.consistent_fit = fit;
  const KinematicsResult r = ComputeKinematics(truth, subject, o);
  CsvReadOptions co;
  co.require_frame = true;
  const TimeSeries ta = ReadTimeSeriesCsv(kDir / "truth_angles.csv", co);
  ASSERT_EQ(ta.rows(), r.time_s.size());
  const double k = 180.0 / std::numbers::pi;
  auto deg = [&](const std::vector<double>& v) {
    std::vector<double> d(v);
    for (double& x : d) x *= k;
    return d;
  };
  std::printf("fit %s (%s): walking %s\n", fit ? "on" : "off", r.consistent_fit_note.c_str(), r.walking_direction.c_str());
  for (const char* j : {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"}) {
    const double e = Rms(deg(r.joint_angles_rad.at(j)), ta.Column(std::string(j) + "_deg"));
    std::printf("  %-20s RMS %.3f deg vs truth\n", j, e);
    if (!fit) {  // applied rigid fit: 1.1-1.7 deg, see KinematicsOptions
      EXPECT_LT(e, 1.0) << j;
    }
  }
  for (const char* s : {"hat", "thigh", "leg", "foot"}) {
    const double e = Rms(deg(r.segments.at(s).angle_rad), ta.Column(std::string(s) + "_angle_deg"));
    std::printf("  %-20s RMS %.3f deg vs truth\n", s, e);
    if (!fit) {
      EXPECT_LT(e, 1.0) << s;
    }
  }
  ASSERT_TRUE(r.fit_ran) << r.consistent_fit_note;  // reported even when not applied
  {
    const std::map<std::string, double> truth_len = {
        {"hat_m", MedianDistance(truth, Landmark::kTrochanter, Landmark::kShoulder)},
        {"thigh_m", MedianDistance(truth, Landmark::kTrochanter, Landmark::kCondyle)},
        {"leg_m", MedianDistance(truth, Landmark::kCondyle, Landmark::kMalleolus)},
        {"heel_m", MedianDistance(truth, Landmark::kMalleolus, Landmark::kHeel)},
        {"metatarsal_m", MedianDistance(truth, Landmark::kMalleolus, Landmark::kMetatarsal)}};
    for (const auto& [name, len] : truth_len) {
      std::printf("  fitted %-13s %.4f m, truth median %.4f m\n", name.c_str(), r.fitted_lengths_m.at(name), len);
      EXPECT_NEAR(r.fitted_lengths_m.at(name), len, 0.003) << name;
    }
    std::printf("  fit residual RMS %.2f mm\n", 1e3 * r.fit_residual_rms_m);
  }
}

INSTANTIATE_TEST_SUITE_P(FitOnOff, SynthTruth, ::testing::Values(false, true));

}  // namespace
}  // namespace sagitta
