// Labelling rules of the acquisition (tracker/acquisition.h): posture and proportion of the six
// blobs, and the confirmation of a labelling by following it over the next frames. Synthetic
// blob lists with known answers: a stick walker in the image (y down) and chance sets of blobs.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/acquisition.h"
#include "tracker/walker_blobs_testing.h"

namespace sagitta {
namespace {

using testing_walker::At;
using testing_walker::Clip;
using testing_walker::MakeClip;
using testing_walker::Walker;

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
