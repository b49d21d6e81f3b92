// Issue 12 item 4 in CI: the DEFAULT processing against the bone truth on realistic-artefact synth
// clips tracked from video (pipeline/skin_artefact_validation_testing.h), on seeds 101 and 102,
// which were NOT used to choose the default (bench/skin_artefact_compare.cpp chose it on seeds
// 1-10; docs/kinematics.md "Defaults chosen on truth"). Issue 12's Numbers: hip angle <= 3.0 deg,
// knee and ankle <= 2.5 deg RMS; joint moments RMS <= 10 % of the truth's peak at each joint; the
// default beats each alternative on the moments' mean RMS. Cost: ~11 s per seed (render 4 s of
// 720p video, calibrate, track): 23 s alone, 55 s measured under `ctest -j2` on the shared 2 cores.
#include "pipeline/skin_artefact_validation_testing.h"

#include <gtest/gtest.h>

namespace sagitta {
namespace {
namespace sav = skin_artefact_validation;

TEST(SkinArtefactTruth, DefaultsOnHeldOutSeedsTrackedFromVideo) {
  // The default IS the artefact-weighted fit (the bench's choice).
  EXPECT_EQ(KinematicsOptions{}.fit.landmark_sigma_m, kSkinArtefactSigmaM);
  EXPECT_TRUE(KinematicsOptions{}.consistent_fit);
  // At the clips' 25 Hz the residual analysis does not apply: every coordinate at 8 Hz.
  EXPECT_TRUE(KinematicsOptions{}.ResidualAnalysisInapplicable(25.0));
  std::array<double, 3> mean_pct{};  // per method, over the seeds
  for (unsigned seed : {101u, 102u}) {
    const std::filesystem::path dir =
        std::filesystem::path(SAGITTA_BINARY_DIR) / "skin_artefact_truth_test" / ("seed_" + std::to_string(seed));
    sav::RenderAndTrack(seed, dir, /*reuse=*/false);
    const dynamics::DynamicsResult truth = sav::TruthLoads(dir / "data");
    const sav::Scores s = sav::Score(dir, KinematicsOptions{}, truth);
    std::printf("seed %u, defaults: angles RMS hip %.2f knee %.2f ankle %.2f deg; moments RMS ankle %.2f knee %.2f hip %.2f %% "
                "of the truth's peak (%.0f %.0f %.0f N·m), %d stance frames\n",
                seed, s.angle_rms_deg[0], s.angle_rms_deg[1], s.angle_rms_deg[2], s.moment_rms_pct[0], s.moment_rms_pct[1],
                s.moment_rms_pct[2], s.moment_peak_Nm[0], s.moment_peak_Nm[1], s.moment_peak_Nm[2], s.stance_frames);
    EXPECT_TRUE(s.fit_applied);
    EXPECT_GE(s.angle_frames, 60);   // most of the 100 frames (77 measured: hip needs the shoulder tracked)
    EXPECT_GE(s.stance_frames, 14);  // Winter's 0.6 s stance at 25 Hz
    EXPECT_LE(s.angle_rms_deg[0], 3.0) << "hip angle, seed " << seed;
    EXPECT_LE(s.angle_rms_deg[1], 2.5) << "knee angle, seed " << seed;
    EXPECT_LE(s.angle_rms_deg[2], 2.5) << "ankle angle, seed " << seed;
    EXPECT_LE(s.moment_rms_pct[0], 10.0) << "ankle moment, seed " << seed;
    EXPECT_LE(s.moment_rms_pct[1], 10.0) << "knee moment, seed " << seed;
    EXPECT_LE(s.moment_rms_pct[2], 10.0) << "hip moment, seed " << seed;
    // The truth is consistent with the synth's motion (forces.csv in the motion's band, synth/grf.h):
    // on the exact BONE landmarks the defaults must come within 6 % of the peak at the hip
    // (1.75 and 3.24 % measured here, 4.7 % worst on seeds 1-10). With Winter's heel-strike
    // transient left in the forces, which nothing in the motion balances, this was 10.5 % on
    // seed 6 (docs/kinematics.md "A physically consistent plate force").
    const LandmarkTable bone = ReadLandmarkCsv(dir / "data" / "truth_bone_m.csv");
    const sav::Scores b = sav::Score(dir, KinematicsOptions{}, truth, std::nullopt, &bone);
    EXPECT_LE(b.moment_rms_pct[2], 6.0) << "hip moment on the exact bones, seed " << seed;
    for (std::size_t m = 0; m < sav::kMethods.size(); ++m) {
      const sav::Scores a = sav::Score(dir, sav::OptionsFor(sav::kMethods[m]), truth);
      mean_pct[m] += (a.moment_rms_pct[0] + a.moment_rms_pct[1] + a.moment_rms_pct[2]) / 6.0;
    }
  }
  std::printf("moments' mean RMS over seeds 101-102: no fit %.3f, rigid fit %.3f, artefact-weighted fit (default) %.3f %% of peak\n",
              mean_pct[0], mean_pct[1], mean_pct[2]);
  // "The default beats each alternative" on the moments' mean RMS: measured 2.705 against 2.735
  // (rigid fit) and 2.820 % (no fit) here; 3.000 against 3.003 / 3.097 % on the choice seeds 1-10.
  // The margin over the rigid fit is below the seed-to-seed scatter (docs/kinematics.md): this
  // guards the ranking the docs report, it does not show the weighted fit better on moments.
  for (std::size_t m = 0; m < 2; ++m) EXPECT_LT(mean_pct[2], mean_pct[m]) << sav::MethodName(sav::kMethods[m]);
}

}  // namespace
}  // namespace sagitta
