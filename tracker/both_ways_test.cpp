// The check both ways (tracker/both_ways.h) on synthetic blob lists of a stick walker with known
// positions: a forward tracking that is right everywhere is confirmed untouched; one that swapped
// two markers, or was labelled one marker up the chain, loses exactly the wrong marker-frames.
#include "tracker/both_ways.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/walker_blobs_testing.h"

namespace sagitta {
namespace {

using testing_walker::Clip;
using testing_walker::MakeClip;

constexpr int kHeel = LandmarkIndex(Landmark::kHeel), kMet = LandmarkIndex(Landmark::kMetatarsal);

// A forward result equal to the truth (every marker tracked at its blob, labelled in frame 0).
std::vector<TrackedFrame> TrackedAsTruth(const Clip& clip) {
  std::vector<TrackedFrame> out;
  for (const FrameDetections& f : clip.frames) {
    TrackedFrame t;
    t.pass = 0;
    t.frame = f.frame;
    t.time_s = f.time_s;
    for (int i = 0; i < kNumLandmarks; ++i) t.points[i] = TrackedPoint{f.blobs[i].center, MarkerStatus::kTracked, 0.9};
    out.push_back(t);
  }
  return out;
}

BothWaysCheck Check(const Clip& clip, std::vector<TrackedFrame>* forward) {
  std::vector<TrackedFrame*> ptr;
  for (TrackedFrame& t : *forward) ptr.push_back(&t);
  TrackOptions opt;
  return CheckBothWays(clip.frames, ptr, /*forward_label_frame=*/0, /*forward_right_to_left=*/false,
                       {{50, 50}, {600, 420}}, 0.0, AcquisitionThresholds{}, opt, cv::Size(800, 600));
}

long long TrackedCount(const std::vector<TrackedFrame>& f) {
  long long n = 0;
  for (const TrackedFrame& t : f)
    for (const TrackedPoint& p : t.points) n += p.status == MarkerStatus::kTracked;
  return n;
}

TEST(BothWays, ARightForwardTrackingIsConfirmedUntouched) {
  // 60 frames (2.4 s) of the walker in view throughout, no chance set.
  const Clip clip = MakeClip(60, 0, 1000);
  std::vector<TrackedFrame> fwd = TrackedAsTruth(clip);
  const BothWaysCheck c = Check(clip, &fwd);
  ASSERT_TRUE(c.checked) << c.note;
  // Labelled again as late as it can (played backwards: one of the last frames), at least
  // min_separation_s after the forward labelling, in the same direction.
  EXPECT_GE(c.label_frame, 50) << c.note;
  EXPECT_FALSE(c.right_to_left);
  // Every marker-frame followed the second time too, and none found apart.
  EXPECT_EQ(c.compared, 60 * kNumLandmarks) << c.note;
  EXPECT_EQ(c.DisagreedTotal(), 0) << c.note;
  EXPECT_EQ(TrackedCount(fwd), 60 * kNumLandmarks);
}

TEST(BothWays, ASwapOfTheFootMarkersLosesExactlyTheSwappedFrames) {
  // The forward tracking exchanged heel and metatarsal from frame 25 to frame 40 (a swap and a
  // swap back): those 16 frames x 2 markers, and only they, are no longer `tracked`.
  const Clip clip = MakeClip(60, 0, 1000);
  std::vector<TrackedFrame> fwd = TrackedAsTruth(clip);
  for (int k = 25; k <= 40; ++k) std::swap(fwd[k].points[kHeel].p, fwd[k].points[kMet].p);
  const BothWaysCheck c = Check(clip, &fwd);
  ASSERT_TRUE(c.checked) << c.note;
  EXPECT_EQ(c.disagreed[kHeel], 16);
  EXPECT_EQ(c.disagreed[kMet], 16);
  EXPECT_EQ(c.DisagreedTotal(), 32);
  for (int k = 0; k < 60; ++k) {
    const bool swapped = k >= 25 && k <= 40;
    for (int i : {kHeel, kMet}) {
      EXPECT_EQ(fwd[k].points[i].status, swapped ? MarkerStatus::kLost : MarkerStatus::kTracked) << k;
      EXPECT_EQ(fwd[k].points[i].confidence == 0.0, swapped) << k;
    }
    EXPECT_EQ(fwd[k].points[0].status, MarkerStatus::kTracked);
    const bool flagged = std::find(fwd[k].flags.begin(), fwd[k].flags.end(), "both_ways:heel") != fwd[k].flags.end();
    EXPECT_EQ(flagged, swapped) << k;
  }
  EXPECT_EQ(TrackedCount(fwd), 60 * kNumLandmarks - 32);
}

TEST(BothWays, WhereTheSecondTrackingMissesTheForwardLabellingTheForwardOneIsKept) {
  // The detections of the heel in frames 0-15 lie 8 px behind where the forward tracking has it
  // (as if its blob had merged with another one there): the second tracking, labelled in frame
  // 59, follows them, so it disagrees with the forward tracking in those 16 frames and misses the
  // forward labelling (frame 0). The forward tracking has the heel on the second labelling's
  // blob: it connects both labellings, the second tracking does not; the forward heel is kept.
  Clip clip = MakeClip(60, 0, 1000);
  std::vector<TrackedFrame> fwd = TrackedAsTruth(clip);
  for (int k = 0; k <= 15; ++k) clip.frames[k].blobs[kHeel].center.x -= 8;
  const BothWaysCheck c = Check(clip, &fwd);
  ASSERT_TRUE(c.checked) << c.note;
  EXPECT_EQ(c.DisagreedTotal(), 0) << c.note;
  EXPECT_EQ(c.kept_forward[kHeel], 16) << c.note;
  EXPECT_EQ(TrackedCount(fwd), 60 * kNumLandmarks);
  // The same displacement in frames 20-35, with agreement on both sides (a swap and back, in
  // one tracking or the other): neither is trusted there.
  Clip mid = MakeClip(60, 0, 1000);
  std::vector<TrackedFrame> fwd2 = TrackedAsTruth(mid);
  for (int k = 20; k <= 35; ++k) mid.frames[k].blobs[kHeel].center.x -= 8;
  const BothWaysCheck c2 = Check(mid, &fwd2);
  ASSERT_TRUE(c2.checked) << c2.note;
  EXPECT_EQ(c2.disagreed[kHeel], 16) << c2.note;
  EXPECT_EQ(c2.kept_forward[kHeel], 0) << c2.note;
}

TEST(BothWays, AForwardLabellingOneMarkerUpIsLostThroughout) {
  // The forward labelling took each upper-chain marker for the one above it (condyle at the
  // trochanter's blob, malleolus at the condyle's: a chain labelled one marker up) and tracked
  // that consistently: every such marker-frame disagrees with the second labelling.
  const Clip clip = MakeClip(60, 0, 1000);
  std::vector<TrackedFrame> fwd = TrackedAsTruth(clip);
  for (TrackedFrame& t : fwd) {
    t.points[3].p = t.points[2].p;
    t.points[2].p = t.points[1].p;
  }
  const BothWaysCheck c = Check(clip, &fwd);
  ASSERT_TRUE(c.checked) << c.note;
  EXPECT_EQ(c.disagreed[2], 60);
  EXPECT_EQ(c.disagreed[3], 60);
  EXPECT_EQ(c.DisagreedTotal(), 120);
  EXPECT_EQ(TrackedCount(fwd), 60 * 4);
}

TEST(BothWays, APassTooShortForASecondLabellingIsNotCheckedAndSaysWhy) {
  // 10 frames (0.36 s after the labelling): no frame min_separation_s (0.5 s) after it.
  const Clip clip = MakeClip(10, 0, 1000);
  std::vector<TrackedFrame> fwd = TrackedAsTruth(clip);
  const BothWaysCheck c = Check(clip, &fwd);
  EXPECT_FALSE(c.checked);
  EXPECT_NE(c.note.find("too soon"), std::string::npos) << c.note;
  EXPECT_EQ(c.compared, 0);
  EXPECT_EQ(TrackedCount(fwd), 10 * kNumLandmarks);
}

}  // namespace
}  // namespace sagitta
