#include "tracker/trunk_swing.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

constexpr int kS = LandmarkIndex(Landmark::kShoulder);
constexpr int kT = LandmarkIndex(Landmark::kTrochanter);
constexpr int kC = LandmarkIndex(Landmark::kCondyle);
constexpr int kM = LandmarkIndex(Landmark::kMalleolus);
constexpr int kH = LandmarkIndex(Landmark::kHeel);

// A pass of n frames at 25 Hz whose shoulder-to-trochanter line (200 px) swings sinusoidally by
// +-amplitude_deg about the vertical over a 1.1 s stride; the other markers hang below it.
std::vector<TrackedFrame> Pass(int n, double amplitude_deg, int pass = 0) {
  std::vector<TrackedFrame> frames(n);
  for (int k = 0; k < n; ++k) {
    TrackedFrame& f = frames[k];
    f.pass = pass;
    f.frame = k;
    f.time_s = k / 25.0;
    const double a = amplitude_deg * std::numbers::pi / 180.0 * std::sin(2 * std::numbers::pi * f.time_s / 1.1);
    const cv::Point2d s(500 + 3.0 * k, 300);
    const cv::Point2d t = s + 200.0 * cv::Point2d(std::sin(a), std::cos(a));
    for (int l = 0; l < kNumLandmarks; ++l) {
      f.points[l].p = t + cv::Point2d(0, 100.0 * l);
      f.points[l].status = MarkerStatus::kTracked;
      f.points[l].confidence = 0.9;
    }
    f.points[kS].p = s;
    f.points[kT].p = t;
  }
  return frames;
}

TEST(TrunkSwing, TheRangeBetweenTheQuantilesOfASinusoidMatchesItsAmplitude) {
  // 40 frames over 1.56 s (more than one 1.1 s period): the 10 % / 90 % quantiles of
  // A sin(phase) lie near +-A sin(0.4 pi) = +-0.951 A.
  for (const double amp : {5.0, 10.0, 20.0}) {
    const TrunkSwingCheck c = MeasureTrunkSwing(Pass(40, amp), 0, kAllLandmarkSet);
    ASSERT_TRUE(c.judged);
    EXPECT_EQ(c.samples, 40);
    EXPECT_NEAR(c.span_s, 39 / 25.0, 1e-9);
    EXPECT_NEAR(c.trunk_swing_deg, 2 * 0.951 * amp, 0.1 * amp) << amp;
  }
}

TEST(TrunkSwing, ATrunkStaysPlausibleAThighSwingDoesNot) {
  // A walking trunk line: +-9 deg (18 deg range, the most the sweep's walkers show); a thigh:
  // +-20 deg (40 deg, an ordinary walk).
  EXPECT_FALSE(MeasureTrunkSwing(Pass(40, 9), 0, kAllLandmarkSet).implausible);
  EXPECT_TRUE(MeasureTrunkSwing(Pass(40, 20), 0, kAllLandmarkSet).implausible);
}

TEST(TrunkSwing, TooFewOrTooCloseSamplesAreNotJudged) {
  std::vector<TrackedFrame> f = Pass(40, 20);
  // 9 frames (0.32 s): neither the count nor the span suffices.
  const TrunkSwingCheck few = MeasureTrunkSwing(std::vector<TrackedFrame>(f.begin(), f.begin() + 9), 0, kAllLandmarkSet);
  EXPECT_FALSE(few.judged);
  EXPECT_FALSE(few.implausible);
  // 12 frames at 100 Hz (0.11 s): enough samples, too short a span.
  std::vector<TrackedFrame> fast = Pass(12, 20);
  for (size_t k = 0; k < fast.size(); ++k) fast[k].time_s = k / 100.0;
  EXPECT_FALSE(MeasureTrunkSwing(fast, 0, kAllLandmarkSet).judged);
  // A shoulder lost in all but 5 frames of the pass.
  for (size_t k = 5; k < f.size(); ++k) f[k].points[kS].status = MarkerStatus::kLost;
  EXPECT_EQ(MeasureTrunkSwing(f, 0, kAllLandmarkSet).samples, 5);
  EXPECT_FALSE(MeasureTrunkSwing(f, 0, kAllLandmarkSet).judged);
  // Without the shoulder in the landmark set.
  LandmarkSet five = kAllLandmarkSet;
  five[kS] = false;
  EXPECT_FALSE(MeasureTrunkSwing(Pass(40, 20), 0, five).judged);
}

TEST(TrunkSwing, OnlyTheFramesOfThePassCount) {
  std::vector<TrackedFrame> a = Pass(40, 20, 0), b = Pass(40, 5, 1);
  a.insert(a.end(), b.begin(), b.end());
  EXPECT_TRUE(MeasureTrunkSwing(a, 0, kAllLandmarkSet).implausible);
  EXPECT_FALSE(MeasureTrunkSwing(a, 1, kAllLandmarkSet).implausible);
}

TEST(TrunkSwing, AnImplausiblePassLosesItsUpperChainAndKeepsTheFoot) {
  std::vector<TrackedFrame> a = Pass(40, 20, 0), b = Pass(40, 5, 1);
  a.insert(a.end(), b.begin(), b.end());
  const TrunkSwingCheck c = RejectImplausibleChain(&a, 0, kAllLandmarkSet);
  ASSERT_TRUE(c.implausible);
  int flagged = 0;
  for (const TrackedFrame& f : a) {
    const bool in0 = f.pass == 0;
    for (const int l : {kS, kT, kC}) {
      EXPECT_EQ(f.points[l].status, in0 ? MarkerStatus::kLost : MarkerStatus::kTracked);
      EXPECT_EQ(f.points[l].confidence, in0 ? 0.0 : 0.9);
    }
    EXPECT_EQ(f.points[kM].status, MarkerStatus::kTracked);
    EXPECT_EQ(f.points[kH].status, MarkerStatus::kTracked);
    for (const std::string& r : f.flags) flagged += r.rfind("trunk_swing:", 0) == 0;
  }
  EXPECT_EQ(flagged, 3 * 40);
  // A plausible pass is left as it was.
  std::vector<TrackedFrame> ok = Pass(40, 5);
  EXPECT_FALSE(RejectImplausibleChain(&ok, 0, kAllLandmarkSet).implausible);
  for (const TrackedFrame& f : ok) {
    EXPECT_TRUE(f.flags.empty());
    EXPECT_EQ(f.points[kS].status, MarkerStatus::kTracked);
  }
}

}  // namespace
}  // namespace sagitta
