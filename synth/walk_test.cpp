// The rigid skeleton and the skin artefact of synth/walk.h: bones exactly rigid at the documented
// constants, bone angles = Winter's marker-line angles, markers = bones when the artefact is off,
// the artefact linear in its scale and bounded by SkinArtefactTable's peaks.
#include "synth/walk.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace sagitta::synth {
namespace {

double Dist(const cv::Point3d& a, const cv::Point3d& b) { return cv::norm(a - b); }

TEST(Walk, SkeletonIsRigidAndFollowsWintersMarkerLines) {
  const GaitModel model;
  const Walk walk(model, WalkOptions{});
  const SkeletonGeometry& g = walk.skeleton();
  // Winter's medians (testdata/winter README: hip-knee 0.314 m, knee-ankle 0.421 m).
  EXPECT_NEAR(g.thigh_m, 0.314, 0.002);
  EXPECT_NEAR(g.leg_m, 0.421, 0.002);
  EXPECT_DOUBLE_EQ(g.hat_m, 0.48);
  using L = sagitta::Landmark;
  for (double t = 0.0; t < 4.0; t += 0.037) {
    auto b = [&](L l) { return walk.BoneLandmark(l, t); };
    ASSERT_NEAR(Dist(b(L::kTrochanter), b(L::kShoulder)), g.hat_m, 1e-12);
    ASSERT_NEAR(Dist(b(L::kTrochanter), b(L::kCondyle)), g.thigh_m, 1e-12);
    ASSERT_NEAR(Dist(b(L::kCondyle), b(L::kMalleolus)), g.leg_m, 1e-12);
    ASSERT_NEAR(Dist(b(L::kMalleolus), b(L::kHeel)), g.heel_m, 1e-12);
    ASSERT_NEAR(Dist(b(L::kMalleolus), b(L::kMetatarsal)), g.metatarsal_m, 1e-12);
    // Segment angles of the bones = those of Winter's (Fourier) marker lines.
    const double tau = walk.Tau(t);
    auto line = [&](WinterMarker from, WinterMarker to) {
      const Eigen::Vector2d d = model.Position(to, tau) - model.Position(from, tau);
      return std::atan2(d.y(), d.x());
    };
    auto bone_line = [&](L from, L to) {
      const cv::Point3d d = b(to) - b(from);
      return std::atan2(d.y, walk.Mirror() * d.x);
    };
    ASSERT_NEAR(bone_line(L::kCondyle, L::kTrochanter), line(WinterMarker::kKnee, WinterMarker::kHip), 1e-12);
    ASSERT_NEAR(bone_line(L::kMalleolus, L::kCondyle), line(WinterMarker::kAnkle, WinterMarker::kKnee), 1e-12);
    ASSERT_NEAR(bone_line(L::kHeel, L::kMetatarsal), line(WinterMarker::kHeel, WinterMarker::kMet5), 1e-12);
    ASSERT_NEAR(bone_line(L::kTrochanter, L::kShoulder), line(WinterMarker::kHip, WinterMarker::kRibcage), 1e-12);
    ASSERT_NEAR(walk.BoneAngles(t).knee_flexion(), bone_line(L::kCondyle, L::kTrochanter) - bone_line(L::kMalleolus, L::kCondyle), 1e-12);
  }
}

TEST(Walk, SkinArtefactIsOffAtScaleZeroLinearInScaleAndBounded) {
  const GaitModel model;
  WalkOptions o0, o1, o2;
  o0.skin_artefact_scale = 0.0;
  o2.skin_artefact_scale = 2.0;
  const Walk w0(model, o0), w1(model, o1), w2(model, o2);
  double max_seen[kNumLandmarks] = {};
  for (double t = 0.0; t < 4.0; t += 0.01) {
    for (sagitta::Landmark l : kAllLandmarks) {
      const int k = LandmarkIndex(l);
      ASSERT_LT(Dist(w0.Landmark(l, t), w0.BoneLandmark(l, t)), 1e-15);
      const cv::Point3d d1 = w1.Landmark(l, t) - w1.BoneLandmark(l, t);
      const cv::Point3d d2 = w2.Landmark(l, t) - w2.BoneLandmark(l, t);
      ASSERT_LT(cv::norm(d2 - 2.0 * d1), 1e-12);
      const SkinArtefact& a = SkinArtefactTable()[k];
      ASSERT_LE(cv::norm(d1), std::hypot(a.axial_m, a.normal_m) * (1 + 1e-5)) << LandmarkName(l);
      max_seen[k] = std::max(max_seen[k], cv::norm(d1));
    }
  }
  // A few mm, reaching its peak somewhere in 4 strides.
  for (int k = 0; k < kNumLandmarks; ++k) {
    const SkinArtefact& a = SkinArtefactTable()[k];
    EXPECT_GT(max_seen[k], 0.9 * std::hypot(a.axial_m, a.normal_m)) << k;
    EXPECT_LT(max_seen[k], 0.005) << k;
  }
}

TEST(Walk, RejectsABadArtefactScale) {
  const GaitModel model;
  WalkOptions o;
  o.skin_artefact_scale = -1.0;
  EXPECT_ANY_THROW(Walk(model, o));
}

}  // namespace
}  // namespace sagitta::synth
