// The whole chain on the bundled sample clip (`sagitta synth` defaults): synth -> calibrate ->
// track -> kinematics -> dynamics, compared with the synthetic truth. Issue 5's end-to-end bars:
// hip, knee and ankle angle RMS error <= 1.0 deg; fitted segment lengths within 3 mm of the
// truth's median marker distances. Issue 4's: tracked marker RMS <= 0.3 px, none tracked while
// hidden.
#include "pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

namespace sagitta {
namespace {
namespace fs = std::filesystem;

TEST(Pipeline, SampleClipMatchesTruth) {
  const fs::path out = fs::path(SAGITTA_BINARY_DIR) / "pipeline_sample_test";
  fs::remove_all(out);
  const PipelineReport rep = RunSample(out);
  ASSERT_TRUE(rep.truth.has_value());
  const TruthComparison& t = *rep.truth;
  EXPECT_LE(t.landmark_rms_px, 0.3);
  EXPECT_EQ(t.tracked_hidden, 0);
  EXPECT_LE(t.hip_rms_deg, 1.0);
  EXPECT_LE(t.knee_rms_deg, 1.0);
  EXPECT_LE(t.ankle_rms_deg, 1.0);
  ASSERT_FALSE(t.length_error_m.empty());
  for (const auto& [name, e] : t.length_error_m) EXPECT_LE(std::fabs(e), 0.003) << name;
  // The sample's stance is Winter's stride with Winter's GRF for the same 56.7 kg subject, so the
  // push-off plantarflexor moment must come out near Winter's Table A.5 peak (-89.7 N m, frame 60).
  // (Newton-Euler vs multibody to 1e-6 needs rigid kinematics: tested in dynamics/.)
  ASSERT_TRUE(rep.dynamics.has_value());
  double ankle_min = 0.0;
  for (double m : rep.dynamics->joints[0].moment_Nm) {
    if (std::isfinite(m)) ankle_min = std::min(ankle_min, m);
  }
  EXPECT_NEAR(ankle_min, -89.7, 0.1 * 89.7);
  EXPECT_TRUE(fs::exists(out / "run.json"));
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "kinematics" / "angles.csv"));
  EXPECT_TRUE(fs::exists(out / "dynamics" / "joint_loads.csv"));
  std::printf("sample: ankle moment peak %.1f N m (Winter A.5: -89.7)\n", ankle_min);
  std::printf("sample: markers RMS %.3f px max %.2f px; angles RMS hip %.2f knee %.2f ankle %.2f deg\n",
              t.landmark_rms_px, t.landmark_max_px, t.hip_rms_deg, t.knee_rms_deg, t.ankle_rms_deg);
  for (const auto& [name, e] : t.length_error_m) std::printf("  %s length error %.2f mm\n", name.c_str(), 1000 * e);
}

}  // namespace
}  // namespace sagitta
