// LegTracker (tracker/leg_tracker.h) on hand-made blob lists with known answers: the sense of the
// foot triangle, and what it does in the assignment.
#include "tracker/leg_tracker.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/walker_blobs_testing.h"

namespace sagitta {
namespace {

using testing_walker::At;
using testing_walker::Walker;

TEST(FootTriangleSense, IsTheTurnOfMalleolusHeelMetatarsalAndAnyExchangeReversesIt) {
  // A foot walking left to right (image y down): heel behind and below, metatarsal ahead and below.
  const cv::Point2d mal(300, 380), heel(278, 400), met(335, 400);
  EXPECT_EQ(FootTriangleSense(mal, heel, met), -1);
  // Walking right to left (mirrored): the other sense.
  EXPECT_EQ(FootTriangleSense({-mal.x, mal.y}, {-heel.x, heel.y}, {-met.x, met.y}), 1);
  // Any two exchanged: reversed.
  EXPECT_EQ(FootTriangleSense(heel, mal, met), 1);
  EXPECT_EQ(FootTriangleSense(met, heel, mal), 1);
  EXPECT_EQ(FootTriangleSense(mal, met, heel), 1);
  // Rotated (a foot rolling over the toes by 60 deg) and moved: the same sense.
  const double c = std::cos(1.047), s = std::sin(1.047);
  auto turn = [&](cv::Point2d p) { return cv::Point2d(500 + c * p.x - s * p.y, 100 + s * p.x + c * p.y); };
  EXPECT_EQ(FootTriangleSense(turn(mal), turn(heel), turn(met)), -1);
  // Flat: the angle at the malleolus 10 deg from a straight line (sine 0.17 < 0.26): not told.
  const double a = 10 * std::numbers::pi / 180;
  EXPECT_EQ(FootTriangleSense({0, 0}, {-30, 0}, {40 * std::cos(a), 40 * std::sin(a)}), 0);
}

// Exchanging the heel's and the metatarsal's blobs keeps every length of the body model when both
// are as far from the malleolus (heel-metatarsal is symmetric, neither reaches the condyle); only
// the sense of the foot triangle tells. Their predictions are made to land nearer each other's
// blob than their own (velocities from a wrong neighbour frame: 55 % of the way across), so the
// exchange costs less; the assignment must still give each marker its own blob.
TEST(LegTracker, AnExchangeOfTwoFootMarkersThatKeepsTheLengthsIsRefusedByTheFootsSense) {
  const cv::Size image(640, 480);
  TrackOptions opt;
  std::vector<Blob> w = Walker({300, 200});
  const int kMal = LandmarkIndex(Landmark::kMalleolus), kHeel = LandmarkIndex(Landmark::kHeel),
            kMet = LandmarkIndex(Landmark::kMetatarsal);
  const cv::Point2d mal = w[kMal].center, heel = mal + 30.0 * cv::Point2d(-0.6, 0.8),
                    met = mal + 30.0 * cv::Point2d(0.8, 0.6);
  w[kHeel] = At(heel);
  w[kMet] = At(met);
  std::array<Blob, kNumLandmarks> start;
  std::array<cv::Point2d, kNumLandmarks> vel{};
  for (int i = 0; i < kNumLandmarks; ++i) start[i] = w[i];
  vel[kHeel] = 0.55 * 25.0 * (met - heel);  // one 25 Hz frame later: past the middle
  vel[kMet] = 0.55 * 25.0 * (heel - met);
  const std::vector<cv::Point2d> statics;
  LegTracker leg(opt, start, 0.0, vel, statics, 20.0);
  leg.Predict(1 / 25.0, image);
  const StepResult r = leg.Update(w);  // the markers stayed where they were
  for (int i = 0; i < kNumLandmarks; ++i) {
    EXPECT_EQ(r.points[i].status, MarkerStatus::kTracked) << LandmarkName(kAllLandmarks[i]);
    EXPECT_LT(cv::norm(r.points[i].p - w[i].center), 1e-6) << LandmarkName(kAllLandmarks[i]) << " at " << r.points[i].p;
  }
}

}  // namespace
}  // namespace sagitta
