// Labelling rules of the acquisition (tracker/acquisition.h): posture and proportion of the six
// blobs, and the confirmation of a labelling by following it over the next frames. Synthetic
// blob lists with known answers: a stick walker in the image (y down) and chance sets of blobs.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/acquisition.h"

namespace sagitta {
namespace {

Blob At(cv::Point2d c, double contrast = 200) {
  Blob b;
  b.center = c;
  b.area_px = 32;
  b.radius_px = std::sqrt(32 / std::numbers::pi);
  b.edge_radius_px = b.radius_px;
  b.contrast = contrast;
  b.peak = contrast + 30;
  b.background = 30;
  b.circularity = 0.9;
  b.score = 0.9;
  b.fill = 1.0;
  b.length_px = b.width_px = 2 * b.radius_px;
  return b;
}

// An upright walker (left to right) with the hip at `hip`: trunk, thigh and shank of 125, 90 and
// 105 px, the thigh flexed `thigh_deg` and the shank `leg_deg` from the vertical (positive =
// distal end ahead), heel 22 px behind and metatarsal 35 px ahead of the malleolus, 20 px below,
// the foot turned toe-up by `foot_deg` about the malleolus (knee flexion = thigh - leg, ankle
// dorsiflexion = foot - leg).
std::vector<Blob> Walker(cv::Point2d hip, double thigh_deg = 10, double leg_deg = -5, double trunk_dx = 5,
                         double thigh_px = 90, double foot_deg = 0) {
  const double r = std::numbers::pi / 180;
  const cv::Point2d s = hip + cv::Point2d(trunk_dx, -125);
  const cv::Point2d c = hip + thigh_px * cv::Point2d(std::sin(thigh_deg * r), std::cos(thigh_deg * r));
  const cv::Point2d m = c + 105 * cv::Point2d(std::sin(leg_deg * r), std::cos(leg_deg * r));
  const double cf = std::cos(foot_deg * r), sf = std::sin(foot_deg * r);
  auto foot = [&](double dx, double dy) { return m + cv::Point2d(dx * cf + dy * sf, dy * cf - dx * sf); };
  return {At(s), At(hip), At(c), At(m), At(foot(-22, 20)), At(foot(35, 20))};
}

TEST(LabelSet, AcceptsUprightWalkersThroughTheGaitCycle) {
  const AcquisitionThresholds th;
  // Hip flexion -20..+45 deg, shank -45..+35 deg (toe-off, swing, heel strike), foot flat; the
  // pairs within the knee's bound (+-85 deg: the next test has the others).
  int tried = 0;
  for (double thigh : {-20.0, 0.0, 25.0, 45.0})
    for (double leg : {-45.0, -30.0, 0.0, 35.0}) {
      if (std::abs(thigh - leg) > 85) continue;
      ++tried;
      EXPECT_TRUE(LabelSet(Walker({300, 300}, thigh, leg), kAllLandmarkSet, false, th).has_value())
          << "thigh " << thigh << " leg " << leg;
    }
  EXPECT_EQ(tried, 15);
  // Phases with the foot turned (thigh, leg, foot): heel strike, toe-off, mid-swing.
  EXPECT_TRUE(LabelSet(Walker({300, 300}, 25, 25, 5, 90, 20), kAllLandmarkSet, false, th).has_value());
  EXPECT_TRUE(LabelSet(Walker({300, 300}, -10, -40, 5, 90, -30), kAllLandmarkSet, false, th).has_value());
  EXPECT_TRUE(LabelSet(Walker({300, 300}, 25, -35, 5, 90, -20), kAllLandmarkSet, false, th).has_value());
}

TEST(LabelSet, RejectsJointAnglesOutsideGait) {
  const AcquisitionThresholds th;
  // Knee flexion 95 deg (a set that once fitted with its condyle on another person's blob:
  // 109 deg) and 85 deg; hyperextension 95 and 85 deg (bounds symmetric: the direction at
  // labelling may be wrong, and then a flexion reads as hyperextension).
  EXPECT_FALSE(LabelSet(Walker({300, 300}, 60, -35), kAllLandmarkSet, false, th).has_value());
  EXPECT_TRUE(LabelSet(Walker({300, 300}, 50, -35), kAllLandmarkSet, false, th).has_value());
  EXPECT_FALSE(LabelSet(Walker({300, 300}, -35, 60), kAllLandmarkSet, false, th).has_value());
  EXPECT_TRUE(LabelSet(Walker({300, 300}, -35, 50), kAllLandmarkSet, false, th).has_value());
  // A bent knee seen with the direction wrong (a walker going left to right, taken as right to
  // left) is still accepted.
  EXPECT_TRUE(LabelSet(Walker({300, 300}, 25, -35), kAllLandmarkSet, true, th).has_value());
  // Ankle 75 deg from the shank's perpendicular (foot flat, shank inclined with the knee 75 deg
  // ahead, its thigh as far back: knee 0) and 65 deg.
  EXPECT_FALSE(LabelSet(Walker({300, 300}, -60, -75), kAllLandmarkSet, false, th).has_value());
  EXPECT_TRUE(LabelSet(Walker({300, 300}, -55, -65), kAllLandmarkSet, false, th).has_value());
  // The same walker mirrored (right to left): the angles are measured in the walking direction.
  std::vector<Blob> mirrored = Walker({300, 300}, 60, -35);
  for (Blob& b : mirrored) b.center.x = 600 - b.center.x;
  EXPECT_FALSE(LabelSet(mirrored, kAllLandmarkSet, true, th).has_value());
  mirrored = Walker({300, 300}, 50, -35);
  for (Blob& b : mirrored) b.center.x = 600 - b.center.x;
  EXPECT_TRUE(LabelSet(mirrored, kAllLandmarkSet, true, th).has_value());
}

TEST(LabelSet, RejectsAFootOutOfProportionWithTheLeg) {
  const AcquisitionThresholds th;
  // Seen in the sweep: shoulder, trochanter and condyle taken from blobs across the view (every
  // segment ~1000 px, in proportion with each other), malleolus and foot from the real foot.
  const cv::Point2d m(1466, 754);
  std::vector<Blob> b = {At({405, 512}), At({1492, 620}), At({446, 702}), At(m), At(m + cv::Point2d(16, 18)),
                         At(m + cv::Point2d(-34, 17))};
  AcquisitionThresholds no_lean = th;
  no_lean.max_trunk_lean_deg = no_lean.max_thigh_lean_deg = no_lean.max_leg_lean_deg = 89.99;
  no_lean.max_knee_flexion_deg = no_lean.max_ankle_deg = 180;
  EXPECT_FALSE(LabelSet(b, kAllLandmarkSet, true, no_lean).has_value());  // foot 0.05 of the leg
  no_lean.min_foot_to_leg = 0;
  EXPECT_TRUE(LabelSet(b, kAllLandmarkSet, true, no_lean).has_value());
}

// Frames of a walker in view from frame `walker_from` on, crossing left to right at 2 px per
// frame (25 Hz), with static background blobs and, in three frames from `chance_from`, a chance
// set of six blobs that fits the body model better (more contrast) than the walker (a passer's
// highlights, texture): consistent from frame to frame, so only its confirmation rejects it.
struct Clip {
  std::vector<FrameDetections> frames;
};

Clip MakeClip(int n, long long walker_from, long long chance_from) {
  Clip c;
  for (int k = 0; k < n; ++k) {
    FrameDetections f;
    f.frame = k;
    f.time_s = k / 25.0;
    if (k >= walker_from) {
      // A gait-like swing of the thigh and shank (the lengths stay the same).
      const double phase = 2 * std::numbers::pi * k / 28.0;
      f.blobs = Walker({200 + 2.0 * k, 300}, 10 + 15 * std::sin(phase), -5 + 20 * std::sin(phase - 1));
    }
    f.blobs.push_back(At({50, 50}, 150));
    f.blobs.push_back(At({600, 420}, 150));
    if (k >= chance_from && k < chance_from + 3) {
      const std::vector<Blob> chance = Walker({520 + 0.5 * (k - chance_from), 260}, 30, -20);
      for (Blob b : chance) {
        b.contrast = 250;
        f.blobs.push_back(b);
      }
    }
    c.frames.push_back(std::move(f));
  }
  return c;
}

// Feeds the clip to an Acquisition as TrackVideo does; the labelled frame (-1: never).
long long LabelFrame(const Clip& clip, std::array<Blob, kNumLandmarks>* labelled,
                     const AcquisitionThresholds& th = {}) {
  Acquisition acq(th, cv::Size(640, 480));
  std::vector<FrameDetections> evicted;
  for (const FrameDetections& f : clip.frames) {
    acq.Add(f, &evicted);
    if (acq.TryLabel()) break;
  }
  if (!acq.labelled() && !acq.TryLabel(/*clip_ended=*/true)) return -1;
  *labelled = acq.LabelledBlobs();
  return acq.frames()[acq.label_index()].frame;
}

TEST(Acquisition, LabelsTheWalkerAndNotAChanceSetThatIsNotFollowed) {
  std::array<Blob, kNumLandmarks> l;
  // The chance set is in frames 20-22, as the walker comes into view: the walker's own blobs are
  // labelled (in frame 20), the chance set is not followed beyond its three frames.
  const Clip clip = MakeClip(60, 20, 20);
  const long long k = LabelFrame(clip, &l);
  EXPECT_EQ(k, 20);
  const std::vector<Blob> truth = Walker({200 + 2.0 * k, 300}, 10 + 15 * std::sin(2 * std::numbers::pi * k / 28.0),
                                         -5 + 20 * std::sin(2 * std::numbers::pi * k / 28.0 - 1));
  for (int i = 0; i < kNumLandmarks; ++i)
    EXPECT_LT(cv::norm(l[i].center - truth[i].center), 1e-6) << "landmark " << i << " frame " << k;
}

TEST(Acquisition, WithoutTheConfirmationTheChanceSetIsLabelled) {
  // The same clip with the confirmation off (min_followed_fraction 0): the chance set, stronger
  // than the walker, is labelled in frame 20. The confirmation is what rejects it above.
  AcquisitionThresholds unconfirmed;
  unconfirmed.min_followed_fraction = 0;
  unconfirmed.max_non_rigidity = 1e300;
  std::array<Blob, kNumLandmarks> l;
  ASSERT_EQ(LabelFrame(MakeClip(60, 20, 20), &l, unconfirmed), 20);
  const std::vector<Blob> chance = Walker({520, 260}, 30, -20);
  for (int i = 0; i < kNumLandmarks; ++i) EXPECT_LT(cv::norm(l[i].center - chance[i].center), 1e-6) << i;
}

TEST(Acquisition, TheWalkersOwnMotionDecidesTheDirectionOverAPasser) {
  // The walker (left to right, 2 px per frame) and, behind, a row of ten highlights moving the
  // other way at 3 px per frame (a second person crossing): the moving blobs' mean shift says
  // right to left. The labelled trunk's own motion decides: left to right, the heel the posterior
  // foot marker (smaller x).
  Clip clip = MakeClip(60, 0, 1000);
  for (FrameDetections& f : clip.frames)
    for (int j = 0; j < 10; ++j) f.blobs.push_back(At({620 - 40.0 * j - 3.0 * f.frame, 40}, 120));
  Acquisition acq(AcquisitionThresholds{}, cv::Size(640, 480));
  std::vector<FrameDetections> evicted;
  for (const FrameDetections& f : clip.frames) {
    acq.Add(f, &evicted);
    if (acq.TryLabel()) break;
  }
  ASSERT_TRUE(acq.labelled());
  EXPECT_FALSE(acq.right_to_left()) << acq.direction_evidence();
  EXPECT_NE(acq.direction_evidence().find("says the other way"), std::string::npos) << acq.direction_evidence();
  const std::array<Blob, kNumLandmarks> l = acq.LabelledBlobs();
  EXPECT_LT(l[4].center.x, l[5].center.x);  // heel behind the metatarsal
}

}  // namespace
}  // namespace sagitta
