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

// A static bright object in the background (random scenes): a lamp (large, saturated, with a
// glow), a sticker (a marker-sized disc on the wall) or a reflective strip (a bright band).
struct Distractor {
  enum class Kind { kLamp, kSticker, kStrip };
  Kind kind = Kind::kSticker;
  cv::Point3d lab;          // centre, lab frame, m (on the wall: z = -2.5)
  double size_m = 0.02;     // diameter (lamp, sticker) or band height (strip)
  double length_m = 0.0;    // strip length along x
  cv::Vec3b bgr{250, 250, 250};
};
const char* DistractorKindName(Distractor::Kind k);

// How a marker looks: flat (uniform disc, the classic synth look), matte white (a lit sphere:
// darker towards the rim), retro-reflective (saturated core with a glow around it).
enum class MarkerLook { kFlat, kMatte, kRetro };

struct SceneOptions {
  cv::Vec3b marker_bgr{245, 245, 245};  // marker colour (BGR)
  MarkerLook marker_look = MarkerLook::kFlat;
  // Body: size relative to the 1.56 m subject (limb widths), clothing and skin colours (BGR).
  double body_scale = 1.0;
  cv::Vec3d shirt_bgr{150, 95, 55}, pants_bgr{70, 55, 50}, skin_bgr{95, 120, 165}, shoe_bgr{40, 38, 36},
      hair_bgr{30, 35, 45};
  // Exposure level (1 = nominal; > 1 saturates bright parts) and white balance per channel (BGR),
  // applied to every colour of the scene before the sensor noise.
  double gain = 1.0;
  cv::Vec3d white_balance_bgr{1.0, 1.0, 1.0};
  bool distractor_ball = true;          // the classic 3 cm ball on a shelf
  std::vector<Distractor> distractors;  // extra static distractors
  // Whole-frame motion blur: the body (and a passer) is rendered at sub-frame times across the
  // exposure and averaged (else only the markers are blurred, the classic synth behaviour).
  bool whole_frame_blur = false;
  // A second, unmarked person walking behind (SceneRenderer::Render's `passer`): drawn at this
  // depth offset from its walk's lab frame, in these colours, scaled like body_scale.
  double passer_z_m = -1.2;
  double passer_scale = 1.0;
  cv::Vec3d passer_shirt_bgr{60, 60, 160}, passer_pants_bgr{40, 40, 40};
  double marker_diameter_m = 0.025;     // marker sphere diameter
  double marker_blur_px = 0.7;          // optical blur sigma at the markers, px (>= 0)
  double exposure_s = 0.004;            // shutter time (motion blur); 0 = none
  int motion_samples = 7;               // sub-frame samples across the exposure (>= 1)
  double noise_sigma = 2.0;             // sensor noise sigma, grey levels of 255 (>= 0)
  bool occlusion = true;                // near arm in front of the body (else drawn behind it)
  double hidden_fraction = 0.5;         // a marker more than this fraction covered is hidden
  std::uint64_t seed = 1;               // background texture and noise
  // The landmarks carrying a marker (a lab's marker subset): the others are not drawn (their
  // truth positions are still computed).
  std::array<bool, kNumLandmarks> landmarks = {true, true, true, true, true, true};
  // Extra markers on the body, not landmarks (absent from every truth file), the landmarks'
  // look and size: ExtraMarkerPositions.
  bool extra_markers = false;
};

// The extra markers of SceneOptions::extra_markers, lab frame, m, from the near-side skin
// markers (shoulder .. metatarsal) of a pose: a pelvis (ASIS) marker 0.09 m anterior of and
// 0.07 m above the trochanter (x body_scale, anterior = the walking direction `mirror`), a
// thigh-cluster marker midway between trochanter and condyle, a shank marker midway between
// condyle and malleolus.
inline constexpr int kNumExtraMarkers = 3;
std::array<cv::Point3d, kNumExtraMarkers> ExtraMarkerPositions(const std::array<cv::Point3d, kNumLandmarks>& landmark,
                                                                double mirror, double body_scale);

struct FrameTruth {
  std::array<cv::Point2d, kNumLandmarks> px;       // distorted image, marker centre at frame time
  std::array<double, kNumLandmarks> radius_px{};   // rendered disc radius
  std::array<double, kNumLandmarks> covered{};     // fraction of the disc hidden (arm or off-image)
  std::array<double, kNumLandmarks> arm_covered{}; // fraction hidden by the arm alone
  std::array<bool, kNumLandmarks> visible{};       // covered <= hidden_fraction
  std::array<double, kNumLandmarks> streak_px{};   // image distance travelled over the exposure
};

class SceneRenderer {
 public:
  // `ray_map` is UndistortedRayMap(camera). Builds the static background (once).
  SceneRenderer(const CameraModel& camera, const cv::Mat& ray_map, const SceneOptions& options);

  const cv::Mat& background() const { return background_; }  // CV_8UC3, no noise
  const CameraModel& camera() const { return camera_; }

  // Renders the frame at clip time t into `out` (CV_8UC3, reallocated only if needed). Noise is
  // seeded by (seed, frame_index), so a frame is reproducible on its own.
  // `passer`: an optional second, unmarked person (drawn behind the subject).
  FrameTruth Render(const Walk& walk, double t, int frame_index, cv::Mat& out, const Walk* passer = nullptr) const;

  // Adds this renderer's sensor noise (seeded by `stream`) to an 8-bit image.
  void AddNoise(cv::Mat& img, std::uint64_t stream) const;

  // Lab position and radius of the static distractor ball.
  cv::Point3d distractor_lab() const { return distractor_lab_; }

 private:
  CameraModel camera_;
  SceneOptions options_;
  cv::Mat background_;
  cv::Point3d distractor_lab_;

  // Draws the body of `pose` (markers if `markers` holds their sub-exposure image centres,
  // radii) back to front into out; returns the near arm's polygons.
  // `extras`: the extra markers' sub-exposure image centres (empty: none), drawn like the
  // landmarks' markers with radius extra_radius.
  std::vector<std::vector<cv::Point>> DrawBody(const BodyPose& pose, double mirror, cv::Mat& out,
                                               const std::array<std::vector<cv::Point2d>, kNumLandmarks>* markers,
                                               const std::array<double, kNumLandmarks>& radius, bool passer,
                                               const std::array<std::vector<cv::Point2d>, kNumExtraMarkers>* extras = nullptr,
                                               const std::array<double, kNumExtraMarkers>& extra_radius = {}) const;
};

// Draws an antialiased disc of radius r centred at `centres` (averaged: motion blur) with an
// erf edge of sigma `blur_px` (combined with the pixel footprint) onto img. Exposed for tests.
void DrawBlurredDisc(cv::Mat& img, const std::vector<cv::Point2d>& centres, double radius_px,
                     double blur_px, const cv::Vec3b& bgr);
// The same with a marker look: kMatte darkens towards the rim (Lambertian sphere lit from the
// camera), kRetro adds a glow (halo) around the disc.
void DrawMarkerDisc(cv::Mat& img, const std::vector<cv::Point2d>& centres, double radius_px, double blur_px,
                    const cv::Vec3b& bgr, MarkerLook look);

}  // namespace sagitta::synth
