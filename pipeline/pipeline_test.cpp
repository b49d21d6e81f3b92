// The whole chain on the bundled sample clip (`sagitta synth` defaults): synth -> calibrate ->
// track -> kinematics -> dynamics, compared with the synthetic truth. The clip's motion is a rigid
// skeleton whose skin markers carry a few mm of soft-tissue artefact (docs/synth.md); the
// kinematics stage applies the consistent (rigid) fit by default. Issue 5's end-to-end bars: hip,
// knee and ankle angle RMS error <= 1.0 deg (against the bone truth here); fitted segment lengths
// within 3 mm of the truth's median marker distances. Issue 4's: tracked marker RMS <= 0.3 px, none
// tracked while hidden.
#include "pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "calibration/camera_model.h"
#include "core/landmark_table.h"
#include "core/subject.h"
#include "kinematics/pixel_input.h"
#include "synth/synth.h"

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
  ASSERT_TRUE(rep.kinematics.consistent_fitted) << rep.kinematics.consistent_fit_note;  // the default
  ASSERT_EQ(t.angle_truth, "bone");
  EXPECT_LE(t.hip_rms_deg, 1.0);
  EXPECT_LE(t.knee_rms_deg, 1.0);
  EXPECT_LE(t.ankle_rms_deg, 1.0);
  ASSERT_FALSE(t.length_error_m.empty());
  for (const auto& [name, e] : t.length_error_m) EXPECT_LE(std::fabs(e), 0.003) << name;
  ASSERT_EQ(t.bone_length_error_m.size(), t.length_error_m.size());
  for (const auto& [name, e] : t.bone_length_error_m) EXPECT_LE(std::fabs(e), 0.003) << name;
  EXPECT_NE(rep.kinematics.biomodel.find("far leg not tracked"), std::string::npos) << rep.kinematics.biomodel;

  // Second method: the same tracked landmarks through kinematics without the fit (filtered
  // markers only). The rigid fit must be at least as close to the bones (0.05 deg slack: skin
  // artefact can move an angle either way).
  {
    const LandmarkTable px = ReadLandmarkCsv(out / "track" / "landmarks_px.csv");
    const CameraModel cam = ReadCalibrationFile(out / "calibration" / "calib.yml");
    KinematicsOptions ko;
    ko.consistent_fit = false;
    const KinematicsResult plain = ComputeKinematics(LandmarksPixelToLab(px, cam), ReadSubjectYaml(out / "sample_data" / "subject.yml"), ko);
    const TruthComparison p = CompareWithTruth(out / "sample_data", rep.track, plain);
    std::printf("sample: vs bone truth, fit applied: hip %.3f knee %.3f ankle %.3f deg; filtered markers: hip %.3f knee %.3f ankle %.3f deg\n",
                t.hip_rms_deg, t.knee_rms_deg, t.ankle_rms_deg, p.hip_rms_deg, p.knee_rms_deg, p.ankle_rms_deg);
    std::printf("sample: vs marker-line truth, fit applied: hip %.3f knee %.3f ankle %.3f deg; filtered markers: hip %.3f knee %.3f ankle %.3f deg\n",
                t.hip_marker_rms_deg, t.knee_marker_rms_deg, t.ankle_marker_rms_deg, p.hip_marker_rms_deg,
                p.knee_marker_rms_deg, p.ankle_marker_rms_deg);
    EXPECT_LE(t.hip_rms_deg, p.hip_rms_deg + 0.05);
    EXPECT_LE(t.knee_rms_deg, p.knee_rms_deg + 0.05);
    EXPECT_LE(t.ankle_rms_deg, p.ankle_rms_deg + 0.05);
  }

  // The sample's stance is Winter's stride with Winter's GRF for the same 56.7 kg subject, so the
  // push-off plantarflexor moment must come out near Winter's Table A.5 peak (-89.7 N m, frame 60).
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
  std::printf("sample: markers RMS %.3f px max %.2f px; angles RMS vs bones hip %.2f knee %.2f ankle %.2f deg\n",
              t.landmark_rms_px, t.landmark_max_px, t.hip_rms_deg, t.knee_rms_deg, t.ankle_rms_deg);
  for (const auto& [name, e] : t.length_error_m) std::printf("  %s length error %.2f mm vs marker median\n", name.c_str(), 1000 * e);
  for (const auto& [name, e] : t.bone_length_error_m) std::printf("  %s length error %.2f mm vs bone\n", name.c_str(), 1000 * e);
}

// A 30 fps clip (most phones) run with the defaults, i.e. tracked at 25 Hz: each sample is the
// frame nearest to k/25 s, up to 16.7 ms off a uniform grid. Before, the kinematics refused the
// times (exit 3 from `sagitta run`); now they are resampled onto the grid, say so, and the angles
// meet the sample clip's bar against the bones at the grid times.
TEST(Pipeline, A30FpsClipWithTheDefaultsIsResampledAndMatchesTruth) {
  const fs::path dir = fs::path(SAGITTA_BINARY_DIR) / "pipeline_30fps_test";
  fs::remove_all(dir);
  synth::SynthOptions so;
  so.fps = 30;
  so.Check();
  synth::SynthesizeDataset(so, dir / "data");
  PipelineOptions o = SynthDatasetOptions(dir / "data", dir / "run");
  o.overlays = false;
  o.exports = false;
  // The truth is compared by the run itself, from the dataset's own directory (not the sample's
  // OUT/sample_data layout: before, the report looked for it only there and threw).
  const PipelineReport rep = RunPipeline(o);
  ASSERT_TRUE(rep.truth.has_value());
  EXPECT_EQ(rep.truth->truth_dir, dir / "data");
  EXPECT_NE(rep.kinematics.time_grid_note.find("resampled onto a uniform grid"), std::string::npos)
      << rep.kinematics.time_grid_note;
  EXPECT_NEAR(rep.kinematics.sample_rate_hz, 25.0, 0.1);
  const TruthComparison& t = *rep.truth;
  std::printf("30 fps at 25 Hz: angles RMS vs bones hip %.2f knee %.2f ankle %.2f deg; %s\n", t.hip_rms_deg,
              t.knee_rms_deg, t.ankle_rms_deg, rep.kinematics.time_grid_note.c_str());
  EXPECT_LE(t.hip_rms_deg, 1.0);
  EXPECT_LE(t.knee_rms_deg, 1.0);
  EXPECT_LE(t.ankle_rms_deg, 1.0);
  ASSERT_TRUE(rep.dynamics.has_value());
  EXPECT_TRUE(fs::exists(dir / "run" / "dynamics" / "joint_loads.csv"));
}

}  // namespace
}  // namespace sagitta
