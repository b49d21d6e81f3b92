// Frame rendering of the synthetic walking scene through the distorted camera.
//
// Scene (lab frame, m): a textured back wall (z = -2.5) and a planked floor (y = 0) with a bright
// tape stripe along the walkway (z in [0.40, 0.45]); a static bright ball about marker size
// (distractor); the body drawn back to front: far arm, far leg (no markers), trunk and head,
// near leg, the near-side markers, the near arm (in front: it hides the trochanter marker when
// it swings across it), the shoulder marker. Markers are spheres rendered as discs centred on
// the exact projection of their centre, with an erf edge (optical blur + pixel integration),
// averaged over the exposure (motion blur); Gaussian sensor noise on every pixel.
//
// Truth visibility comes from the same geometry that is drawn: the fraction of a marker's disc
// covered by the near-arm polygons (as rasterised) or lying outside the image; a marker more
// than half covered is hidden.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "synth/camera_model.h"
#include "synth/walk.h"

namespace sagitta::synth {

struct SceneOptions {
  cv::Vec3b marker_bgr{245, 245, 245};  // marker colour (BGR)
  double marker_diameter_m = 0.025;     // marker sphere diameter
  double marker_blur_px = 0.7;          // optical blur sigma at the markers, px (>= 0)
  double exposure_s = 0.004;            // shutter time (motion blur); 0 = none
  int motion_samples = 7;               // sub-frame samples across the exposure (>= 1)
  double noise_sigma = 2.0;             // sensor noise sigma, grey levels of 255 (>= 0)
  bool occlusion = true;                // near arm in front of the body (else drawn behind it)
  double hidden_fraction = 0.5;         // a marker more than this fraction covered is hidden
  std::uint64_t seed = 1;               // background texture and noise
};

struct FrameTruth {
  std::array<cv::Point2d, kNumLandmarks> px;       // distorted image, marker centre at frame time
  std::array<double, kNumLandmarks> radius_px{};   // rendered disc radius
  std::array<double, kNumLandmarks> covered{};     // fraction of the disc hidden (arm or off-image)
  std::array<double, kNumLandmarks> arm_covered{}; // fraction hidden by the arm alone
  std::array<bool, kNumLandmarks> visible{};       // covered <= hidden_fraction
};

class SceneRenderer {
 public:
  // `ray_map` is UndistortedRayMap(camera). Builds the static background (once).
  SceneRenderer(const CameraModel& camera, const cv::Mat& ray_map, const SceneOptions& options);

  const cv::Mat& background() const { return background_; }  // CV_8UC3, no noise
  const CameraModel& camera() const { return camera_; }

  // Renders the frame at clip time t into `out` (CV_8UC3, reallocated only if needed). Noise is
  // seeded by (seed, frame_index), so a frame is reproducible on its own.
  FrameTruth Render(const Walk& walk, double t, int frame_index, cv::Mat& out) const;

  // Adds this renderer's sensor noise (seeded by `stream`) to an 8-bit image.
  void AddNoise(cv::Mat& img, std::uint64_t stream) const;

  // Lab position and radius of the static distractor ball.
  cv::Point3d distractor_lab() const { return distractor_lab_; }

 private:
  CameraModel camera_;
  SceneOptions options_;
  cv::Mat background_;
  cv::Point3d distractor_lab_;
};

// Draws an antialiased disc of radius r centred at `centres` (averaged: motion blur) with an
// erf edge of sigma `blur_px` (combined with the pixel footprint) onto img. Exposed for tests.
void DrawBlurredDisc(cv::Mat& img, const std::vector<cv::Point2d>& centres, double radius_px,
                     double blur_px, const cv::Vec3b& bgr);

}  // namespace sagitta::synth
