// The change gate on synthetic frames: a static textured scene under fresh sensor noise keeps it
// closed (up to its heartbeat), a small marker appearing or a 1 px camera shift opens it.
#include "tracker/change_gate.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace sagitta {
namespace {

// A textured scene (smooth random texture, 30..220 grey levels) in BGR.
cv::Mat Scene(int seed, cv::Size size = cv::Size(1280, 720)) {
  cv::Mat small(23, 40, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(small, cv::RNG::UNIFORM, 30, 220);
  cv::Mat big;
  cv::resize(small, big, size, 0, 0, cv::INTER_CUBIC);
  return big;
}

cv::Mat WithNoise(const cv::Mat& clean, double sigma, cv::RNG* rng) {
  cv::Mat noise(clean.size(), CV_16SC3), f;
  rng->fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  clean.convertTo(f, CV_16SC3);
  cv::Mat out;
  cv::add(f, noise, f);
  f.convertTo(out, CV_8UC3);  // saturating
  return out;
}

TEST(ChangeGate, StaticSceneUnderNoiseStaysClosedUpToItsHeartbeat) {
  const cv::Mat clean = Scene(1, cv::Size(640, 360));  // 14,400 blocks
  for (double sigma : {1.0, 4.0, 8.0}) {  // the sweep's sensor noise range
    cv::RNG rng(7);
    ChangeGate gate({.noise_sigma = sigma, .max_interval_s = 0.5});
    int searched = 0;
    for (int i = 0; i < 100; ++i) searched += gate.NeedsSearch(WithNoise(clean, sigma, &rng), i / 25.0);
    // 4 s at 25 Hz: the first frame and a heartbeat every 0.5 s (13 frames apart: 8 in all).
    EXPECT_EQ(searched, 8) << "sigma " << sigma << ", level " << gate.level();
    EXPECT_EQ(gate.skipped(), 100 - searched);
  }
}

TEST(ChangeGate, SmallMarkerAppearingOpensIt) {
  const cv::Mat clean = Scene(2);
  cv::RNG rng(3);
  ChangeGate gate({.noise_sigma = 4.0, .max_interval_s = 10.0});
  ASSERT_TRUE(gate.NeedsSearch(WithNoise(clean, 4.0, &rng), 0.0));  // the first frame
  ASSERT_FALSE(gate.NeedsSearch(WithNoise(clean, 4.0, &rng), 0.04));
  // A 3 px marker (a plus-shaped disc of radius 1) 60 grey levels above its background, across
  // a block edge.
  cv::Mat marked = clean.clone();
  cv::Mat mask(clean.size(), CV_8UC1, cv::Scalar(0));
  cv::circle(mask, cv::Point(643, 361), 1, cv::Scalar(255), cv::FILLED);
  cv::add(clean, cv::Scalar::all(60), marked, mask);
  EXPECT_TRUE(gate.NeedsSearch(WithNoise(marked, 4.0, &rng), 0.08));
  // ... and the marked frame is the reference now: unchanged again.
  EXPECT_FALSE(gate.NeedsSearch(WithNoise(marked, 4.0, &rng), 0.12));
}

TEST(ChangeGate, OnePixelCameraShiftOpensIt) {
  // A wall with a door frame and a poster: sharp edges of 60-100 grey levels.
  cv::Mat clean = Scene(3);
  cv::rectangle(clean, cv::Rect(300, 100, 120, 500), cv::Scalar::all(40), cv::FILLED);
  cv::rectangle(clean, cv::Rect(800, 200, 200, 150), cv::Scalar(200, 180, 230), cv::FILLED);
  cv::RNG rng(5);
  ChangeGate gate({.noise_sigma = 2.0, .max_interval_s = 10.0});
  ASSERT_TRUE(gate.NeedsSearch(WithNoise(clean, 2.0, &rng), 0.0));
  ASSERT_FALSE(gate.NeedsSearch(WithNoise(clean, 2.0, &rng), 0.04));
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, 0);
  cv::warpAffine(clean, shifted, m, clean.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  // An edge moving by 1 px moves its blocks' means by a quarter of its contrast: a panning
  // camera keeps the search running on every frame.
  EXPECT_TRUE(gate.NeedsSearch(WithNoise(shifted, 2.0, &rng), 0.08));
}

TEST(ChangeGate, LevelFollowsTheNoise) {
  EXPECT_DOUBLE_EQ(ChangeGate({.noise_sigma = 1.0}).level(), ChangeGate::kMinLevel);
  EXPECT_NEAR(ChangeGate({.noise_sigma = 8.0}).level(), 5.0 * std::sqrt(2.0) * 8.0 / 4.0, 1e-12);
  EXPECT_THROW(ChangeGate({.noise_sigma = -1.0}), std::exception);
}

}  // namespace
}  // namespace sagitta
