#include "tracker/blob_detector.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "tracker/test_clip.h"

namespace sagitta {
namespace {

// Discs at random sub-pixel centres on a textured background with sensor noise: the weighted
// centroid must find the rendered centre (ground truth) to well under the tracker's 0.3 px bar.
TEST(BlobDetector, SubpixelCentroidOfRenderedDiscs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  BlobDetectorOptions opt;
  opt.threshold = 150;  // the test background is 40..90
  BlobDetector det(opt);
  double sum2 = 0, worst = 0;
  int n = 0;
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat1f img = testclip::Background({320, 240}, trial + 1);
    std::vector<cv::Point2d> truth;
    for (int k = 0; k < 4; ++k) {
      const cv::Point2d c(40 + 70 * k + 10 * u(rng), 60 + 120 * u(rng));
      const double r = 2.5 + 4.5 * u(rng);
      testclip::AddDisc(img, c, r, 200 + 50 * u(rng));
      truth.push_back(c);
    }
    const cv::Mat3b frame = testclip::ToFrame(img, 2.0, rng);
    std::vector<Blob> blobs;
    det.Detect(frame, cv::Rect(0, 0, frame.cols, frame.rows), &blobs);
    ASSERT_EQ(blobs.size(), truth.size()) << "trial " << trial;
    for (const cv::Point2d& c : truth) {
      double best = 1e9;
      for (const Blob& b : blobs) best = std::min(best, cv::norm(b.center - c));
      sum2 += best * best;
      worst = std::max(worst, best);
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  EXPECT_LT(rms, 0.1) << "px";
  EXPECT_LT(worst, 0.3) << "px";
}

TEST(BlobDetector, WindowGivesSameCentroidAsFullFrame) {
  std::mt19937 rng(3);
  cv::Mat1f img = testclip::Background({200, 200}, 5);
  testclip::AddDisc(img, {100.37, 80.81}, 4.0, 230);
  const cv::Mat3b frame = testclip::ToFrame(img, 1.0, rng);
  BlobDetector det(BlobDetectorOptions{});
  std::vector<Blob> full, win;
  det.Detect(frame, cv::Rect(0, 0, 200, 200), &full);
  det.Detect(frame, cv::Rect(80, 60, 41, 41), &win);
  ASSERT_EQ(full.size(), 1u);
  ASSERT_EQ(win.size(), 1u);
  EXPECT_NEAR(full[0].center.x, win[0].center.x, 1e-9);
  EXPECT_NEAR(full[0].center.y, win[0].center.y, 1e-9);
  EXPECT_FALSE(win[0].touches_roi_border);
}

// A floor stripe is not a marker; a half-hidden disc is kept (the tracker fits its circle) but
// scores far below an intact one.
TEST(BlobDetector, RejectsStripeAndHalfDisc) {
  std::mt19937 rng(4);
  cv::Mat1f img = testclip::Background({300, 200}, 9);
  cv::rectangle(img, cv::Rect(10, 170, 280, 6), 230, cv::FILLED);
  testclip::AddDisc(img, {150, 80}, 6.0, 230);
  cv::rectangle(img, cv::Rect(150, 60, 20, 40), 60, cv::FILLED);  // hides the right half
  testclip::AddDisc(img, {60, 60}, 5.0, 230);                    // an intact one
  const cv::Mat3b frame = testclip::ToFrame(img, 1.0, rng);
  BlobDetector det(BlobDetectorOptions{});
  std::vector<Blob> blobs;
  det.Detect(frame, cv::Rect(0, 0, 300, 200), &blobs);
  ASSERT_EQ(blobs.size(), 2u);
  const Blob& intact = blobs[0].center.x < 100 ? blobs[0] : blobs[1];
  const Blob& half = blobs[0].center.x < 100 ? blobs[1] : blobs[0];
  EXPECT_NEAR(intact.center.x, 60, 0.2);
  EXPECT_GT(intact.circularity, 0.85);
  EXPECT_LT(half.circularity, 0.65);
  EXPECT_LT(half.area_px, 0.65 * intact.area_px * 36.0 / 25.0);
}

TEST(BlobDetector, ColourMarkersByHsvRange) {
  cv::Mat3b img(120, 160, cv::Vec3b(60, 50, 40));
  cv::circle(img, {50, 60}, 6, cv::Scalar(40, 200, 40), cv::FILLED, cv::LINE_8);   // green
  cv::circle(img, {110, 60}, 6, cv::Scalar(240, 240, 240), cv::FILLED, cv::LINE_8);  // white
  BlobDetectorOptions o;
  o.marker = MarkerKind::kColor;
  BlobDetector det(o);
  std::vector<Blob> blobs;
  det.Detect(img, cv::Rect(0, 0, 160, 120), &blobs);
  ASSERT_EQ(blobs.size(), 1u);
  // A filled integer circle is symmetric about its centre pixel.
  EXPECT_NEAR(blobs[0].center.x, 50, 1e-6);
  EXPECT_NEAR(blobs[0].center.y, 60, 1e-6);
}

// Adaptive detection (no brightness threshold): small, dim discs (peaks 100..150, far below the
// old fixed level of 200) on the textured background, one more on a bright "shirt" wider than
// the opening (min(B,G,R) 200 there: a fixed threshold below 200 would take the shirt), all
// found at their rendered centres; the shirt itself is not a blob.
TEST(BlobDetector, AdaptiveFindsDimSmallMarkersByLocalContrast) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  BlobDetectorOptions opt;  // threshold 0: adaptive
  BlobDetector det(opt);
  ASSERT_TRUE(det.adaptive());
  double sum2 = 0, worst = 0;
  int n = 0;
  for (int trial = 0; trial < 30; ++trial) {
    cv::Mat1f img = testclip::Background({320, 240}, trial + 31);
    cv::rectangle(img, cv::Rect(200, 20, 100, 200), 200, cv::FILLED);
    std::vector<cv::Point2d> truth;
    for (int k = 0; k < 3; ++k) {
      const cv::Point2d c(30 + 55 * k + 10 * u(rng), 40 + 160 * u(rng));
      testclip::AddDisc(img, c, 1.8 + 1.5 * u(rng), 100 + 50 * u(rng));
      truth.push_back(c);
    }
    const cv::Point2d on_shirt(240 + 20 * u(rng), 60 + 120 * u(rng));
    testclip::AddDisc(img, on_shirt, 3.0, 250);
    truth.push_back(on_shirt);
    const cv::Mat3b frame = testclip::ToFrame(img, 2.0, rng);
    std::vector<Blob> blobs;
    det.Detect(frame, cv::Rect(0, 0, frame.cols, frame.rows), &blobs, 20.0);
    ASSERT_EQ(blobs.size(), truth.size()) << "trial " << trial;
    for (const cv::Point2d& c : truth) {
      double best = 1e9;
      for (const Blob& b : blobs) best = std::min(best, cv::norm(b.center - c));
      sum2 += best * best;
      worst = std::max(worst, best);
      ++n;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("[ figures  ] adaptive detection of dim small discs: RMS %.3f px, max %.3f px\n", rms, worst);
  EXPECT_LT(rms, 0.15) << "px";
  EXPECT_LT(worst, 0.5) << "px";
}

// A marker next to a wide, less bright region (a hand beside the trochanter marker, a light
// sleeve) merges with it at a low whole-frame level into a blob larger than any marker; it is
// still found, where rendered, by searching that region again at higher levels. A uniformly
// bright wide stripe (a reflective strip along the wall) stays rejected: it has no brighter part.
TEST(BlobDetector, AdaptiveSplitsAMarkerFromTheHandItTouches) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  BlobDetectorOptions opt;  // threshold 0: adaptive
  BlobDetector det(opt);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat1f img = testclip::Background({320, 240}, trial + 61);
    // A forearm seen edge-on: 100 x 8 px at skin-like 120 (the background is 40..90; narrower
    // than the opening, so all of it stands out, and longer than any streak: merged with the
    // marker at its end it is too large to be a marker).
    const cv::Point hand(130 + static_cast<int>(60 * u(rng)), 60 + static_cast<int>(100 * u(rng)));
    cv::rectangle(img, cv::Rect(hand.x - 100, hand.y - 4, 100, 8), 120, cv::FILLED);
    const cv::Point2d marker(hand.x + 1.5 + u(rng), hand.y + 2 * (u(rng) - 0.5));
    testclip::AddDisc(img, marker, 3.0, 240);
    cv::rectangle(img, cv::Rect(0, 220, 320, 5), 235, cv::FILLED);  // the strip
    const cv::Mat3b frame = testclip::ToFrame(img, 2.0, rng);
    std::vector<Blob> blobs;
    det.Detect(frame, cv::Rect(0, 0, frame.cols, frame.rows), &blobs, 20.0, /*split_large=*/true);
    double best = 1e9;
    for (const Blob& b : blobs) {
      best = std::min(best, cv::norm(b.center - marker));
      EXPECT_FALSE(b.center.y > 215 && b.center.y < 230) << "a piece of the strip, trial " << trial;
    }
    EXPECT_LT(best, 0.5) << "trial " << trial;
    worst = std::max(worst, best);
  }
  std::printf("[ figures  ] marker touching a hand, whole-frame adaptive search: max error %.3f px\n", worst);
}

// A motion-blurred disc is a streak (the disc averaged over its path during the exposure, so a
// long one is dim: its pixels are covered for 2r / length of the exposure): up to 30 px long it
// is kept as a marker (not circular, but a filled stadium) and its intensity centroid is the
// exposure-mean position, the path's midpoint (rendered ground truth). On an even background
// (trousers, a shoe): the test background's texture varies by as much as a 30 px streak's
// contrast.
TEST(BlobDetector, MotionBlurStreakCentroidIsTheExposureMean) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  BlobDetector det(BlobDetectorOptions{});
  double worst = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const double len = 8 + 22 * u(rng), ang = CV_PI * u(rng), r = 3 + 1.5 * u(rng);
    const cv::Point2d mid(80 + 10 * u(rng), 60 + 10 * u(rng)), dir(std::cos(ang), std::sin(ang));
    cv::Mat1f img(120, 160, 60.0f);
    cv::Mat1f acc(img.size(), 0.0f);
    constexpr int kSteps = 61;
    for (int s = 0; s < kSteps; ++s) {
      cv::Mat1f one = img.clone();
      testclip::AddDisc(one, mid + dir * (len * (s / (kSteps - 1.0) - 0.5)), r, 240);
      acc += one / kSteps;
    }
    const cv::Mat3b frame = testclip::ToFrame(acc, 1.5, rng);
    std::vector<Blob> blobs;
    det.Detect(frame, cv::Rect(0, 0, frame.cols, frame.rows), &blobs, 30.0);
    ASSERT_EQ(blobs.size(), 1u) << "trial " << trial << " length " << len;
    worst = std::max(worst, cv::norm(blobs[0].center - mid));
    if (len > 5 * r) {  // elongated 3.5:1 and more
      EXPECT_TRUE(blobs[0].streak) << len;
    }
  }
  std::printf("[ figures  ] streaks 8..30 px: centroid within %.3f px of the exposure mean\n", worst);
  EXPECT_LT(worst, 0.2);
}

// Coloured markers by chroma (no HSV range given): a green disc and a magenta one are found, a
// white one and the grey background are not.
TEST(BlobDetector, ColourMarkersByChroma) {
  std::mt19937 rng(13);
  cv::Mat3b img(120, 200, cv::Vec3b(90, 95, 100));
  cv::circle(img, {40, 60}, 5, cv::Scalar(40, 200, 40), cv::FILLED, cv::LINE_8);
  cv::circle(img, {100, 60}, 5, cv::Scalar(200, 40, 210), cv::FILLED, cv::LINE_8);
  cv::circle(img, {160, 60}, 5, cv::Scalar(240, 240, 240), cv::FILLED, cv::LINE_8);
  BlobDetectorOptions o;
  o.marker = MarkerKind::kColor;
  o.color_cue = ColorCue::kChroma;
  BlobDetector det(o);
  ASSERT_TRUE(det.adaptive());
  std::vector<Blob> blobs;
  det.Detect(img, cv::Rect(0, 0, img.cols, img.rows), &blobs, 40.0);
  ASSERT_EQ(blobs.size(), 2u);
  for (const Blob& b : blobs) {
    EXPECT_NEAR(b.center.y, 60, 1e-6);
    EXPECT_TRUE(std::abs(b.center.x - 40) < 1e-6 || std::abs(b.center.x - 100) < 1e-6) << b.center.x;
  }
}

TEST(BlobDetector, OptionsAreChecked) {
  BlobDetectorOptions o;
  o.threshold = 300;
  EXPECT_THROW(BlobDetector{o}, InputError);
  o = {};
  o.max_area_px = 1;
  EXPECT_THROW(BlobDetector{o}, InputError);
}

}  // namespace
}  // namespace sagitta
