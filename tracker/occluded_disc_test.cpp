#include "tracker/occluded_disc.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tracker/blob_detector.h"
#include "tracker/test_clip.h"

namespace sagitta {
namespace {

// The marker's reference appearance (edge radius): the uncovered disc of radius r at (40.3, 40.6)
// on an 80 x 80 background (texture seed `seed`), detected.
std::vector<Blob> UncoveredDisc(BlobDetector& det, double r, unsigned seed, std::mt19937& rng) {
  cv::Mat1f ref = testclip::Background({80, 80}, seed);
  testclip::AddDisc(ref, {40.3, 40.6}, r, 230);
  std::vector<Blob> full;
  det.Detect(testclip::ToFrame(ref, 1.0, rng), cv::Rect(0, 0, 80, 80), &full);
  return full;
}

// A disc 10..50 % covered by a straight occluder (dark or lighter than the background, edge
// vertical or horizontal): the centroid of what is left is biased by up to ~0.4 radius; the
// occluded-disc model with the known radius recovers the centre and the covered fraction
// (ground truth: the rendered geometry).
TEST(OccludedDisc, FitOfPartlyCoveredDisc) {
  std::mt19937 rng(8);
  BlobDetectorOptions opt;
  opt.threshold = 150;
  BlobDetector det(opt);
  const double r = 5.0;
  const std::vector<Blob> full = UncoveredDisc(det, r, 2, rng);
  ASSERT_EQ(full.size(), 1u);
  double worst_fit = 0, worst_centroid = 0, worst_cover = 0;
  auto segment = [&](double h) {  // fraction of the disc beyond a line at distance h
    return (r * r * std::acos(h / r) - h * std::sqrt(r * r - h * h)) / (CV_PI * r * r);
  };
  for (bool vertical : {true, false})
    for (float arm : {60.f, 120.f})
      for (double cover : {0.1, 0.2, 0.3, 0.4, 0.5}) {
        cv::Mat1f img = testclip::Background({80, 80}, 2);
        const cv::Point2d c(40.3, 40.6);
        testclip::AddDisc(img, c, r, 230);
        double lo = -r, hi = r;
        for (int it = 0; it < 60; ++it) {
          const double h = 0.5 * (lo + hi);
          (segment(h) > cover ? lo : hi) = h;
        }
        // The occluder covers whole pixels from `e` on: its edge is at e - 0.5.
        const int e = cvRound((vertical ? c.x : c.y) + lo + 0.5);
        const double truth = segment(e - 0.5 - (vertical ? c.x : c.y));
        cv::rectangle(img, vertical ? cv::Rect(e, 20, 20, 40) : cv::Rect(20, e, 40, 20), arm,
                      cv::FILLED);
        std::vector<Blob> blobs;
        BlobDetectorOptions o;
        o.threshold = 150;
        o.min_circularity = 0.1;
        BlobDetector loose(o);
        loose.Detect(testclip::ToFrame(img, 1.0, rng), cv::Rect(0, 0, 80, 80), &blobs);
        ASSERT_EQ(blobs.size(), 1u) << cover;
        const OccludedDiscFit fit =
            FitOccludedDisc(blobs[0], full[0].edge_radius_px, cv::Rect(0, 0, 80, 80));
        ASSERT_TRUE(fit.ok) << cover;
        worst_fit = std::max(worst_fit, cv::norm(fit.center - c));
        worst_centroid = std::max(worst_centroid, cv::norm(blobs[0].center - c));
        worst_cover = std::max(worst_cover, std::abs(fit.covered - truth));
        EXPECT_EQ(fit.outside, 0.0);
      }
  std::printf("[ figures  ] occluded disc: centroid error up to %.2f px, model fit %.2f px, "
              "covered fraction within %.3f\n", worst_centroid, worst_fit, worst_cover);
  EXPECT_GT(worst_centroid, 1.0);  // the problem is real
  EXPECT_LT(worst_fit, 0.35);
  EXPECT_LT(worst_cover, 0.05);
}

// A disc cut by the image border: the part outside is counted as covered.
TEST(OccludedDisc, FitAtTheImageBorder) {
  std::mt19937 rng(9);
  BlobDetectorOptions opt;
  opt.threshold = 150;
  opt.min_circularity = 0.1;
  BlobDetector det(opt);
  const double r = 5.0;
  const std::vector<Blob> full = UncoveredDisc(det, r, 3, rng);
  ASSERT_EQ(full.size(), 1u);
  for (double x : {1.5, 3.0}) {  // the image edge is at -0.5
    cv::Mat1f img = testclip::Background({80, 80}, 3);
    const cv::Point2d c(x, 40.6);
    testclip::AddDisc(img, c, r, 230);
    std::vector<Blob> blobs;
    det.Detect(testclip::ToFrame(img, 1.0, rng), cv::Rect(0, 0, 80, 80), &blobs);
    ASSERT_EQ(blobs.size(), 1u);
    const OccludedDiscFit fit = FitOccludedDisc(blobs[0], full[0].edge_radius_px, cv::Rect(0, 0, 80, 80));
    const double h = x + 0.5;
    const double truth = (r * r * std::acos(h / r) - h * std::sqrt(r * r - h * h)) / (CV_PI * r * r);
    EXPECT_LT(cv::norm(fit.center - c), 0.35) << x;
    EXPECT_NEAR(fit.outside, truth, 0.05) << x;
  }
}

}  // namespace
}  // namespace sagitta
