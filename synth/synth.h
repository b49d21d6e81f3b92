// `sagitta synth`: a synthetic side-view walking dataset with ground truth (docs/synth.md).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "synth/camera_model.h"
#include "synth/gait_model.h"
#include "synth/scene.h"
#include "synth/walk.h"

namespace sagitta::synth {

struct SynthOptions {
  int width = 1280;                 // image width, px, in [320, 3840]
  int height = 720;                 // image height, px, in [240, 2160]
  int fps = 25;                     // frame rate: 25, 30, 50, 60 or 120
  double duration_s = 4.0;          // clip length, s, in (0, 60]
  std::string direction = "ltr";    // walking direction in the image: "ltr" or "rtl"
  std::string marker = "white";     // "white" (flat bright disc, the classic look), "matte" (matte
                                    // white sphere), "retro" (saturated retro-reflective with a
                                    // glow) or "color"
  std::array<int, 3> marker_rgb = {40, 210, 60};  // marker colour when marker == "color" (R,G,B)
  double marker_size_mm = 25.0;     // marker sphere diameter, mm, in [5, 60]
  double marker_size_px = 0.0;      // if > 0: diameter in px at the walking plane, image centre
                                    // (overrides marker_size_mm)
  double noise = 2.0;               // sensor noise sigma, grey levels (of 255), in [0, 30]
  bool occlusion = true;            // near arm swings in front of the body (hides the trochanter)
  std::uint64_t seed = 1;           // texture, noise and a small start-phase offset
  double exposure_s = 0.004;        // shutter time for marker motion blur, s, in [0, 1/fps]
  double marker_blur_px = 0.7;      // optical blur sigma at the markers, px, in [0, 3]
  int crf = 20;                     // x264 quality (constant rate factor), in [0, 51]
  bool calibration_images = true;   // write calib/ (views and plane image)
  // Soft-tissue artefact of the skin markers (docs/synth.md): "small" (a few mm, the default),
  // "realistic" (7-20 mm peak-to-peak as on people, varied by the seed) or "none".
  std::string skin_artefact = "small";
  // The force plate (forces.csv; synth/grf.h): "motion_band" (the default) = Winter's stance
  // projected onto the motion's Fourier harmonics, consistent with the band-limited motion, so
  // the joint loads of the bones balance; "as_measured" = Winter's 70 Hz samples, heel-strike
  // transient included (on this motion nothing decelerates to balance it).
  std::string plate_force = "motion_band";
  // The landmarks carrying a marker (`--landmarks`, a lab's marker subset; at least one): only
  // these are drawn, and truth_px.csv has only their columns (truth_m, truth_angles and the
  // bone truth keep all six: the body's motion).
  std::array<bool, kNumLandmarks> landmarks = {true, true, true, true, true, true};
  // Extra markers on the body (`--extra-markers`): pelvis ASIS, mid-thigh, mid-shank
  // (scene.h ExtraMarkerPositions), the landmarks' look; in no truth file.
  bool extra_markers = false;

  // --- scene variety (set by RandomSceneOptions, synth/random_scene.h; the defaults are the
  // classic scene above) ---
  double gain = 1.0;                                   // exposure level, in [0.2, 3]
  std::array<double, 3> white_balance_rgb = {1.0, 1.0, 1.0};  // per channel, each in [0.5, 2]
  std::array<int, 3> shirt_rgb = {55, 95, 150}, pants_rgb = {50, 55, 70}, skin_rgb = {165, 120, 95};
  double subject_height_m = 1.56;   // Winter's subject scaled in size, in [1.0, 2.1]
  double speed_mps = 0.0;           // walking speed; 0 = Winter's (1.43 m/s x height / 1.56 m)
  // < 0: the walk is centred on the clip (classic); >= 0: the subject enters the view after
  // lead_in_s seconds of empty scene (the trochanter reaches the image centre later).
  double lead_in_s = -1.0;
  FramingOptions framing;           // camera pose (camera_model.h)
  bool distractor_ball = true;      // the classic ball on a shelf
  std::vector<Distractor> distractors;
  bool whole_frame_blur = false;    // body motion blur by sub-frame renders (scene.h)
  // A second, unmarked person walking behind the subject.
  bool passer = false;
  double passer_height_m = 1.75, passer_speed_mps = 1.3, passer_z_m = -1.2;
  bool passer_right_to_left = true;
  double passer_centre_time_s = 2.0;  // clip time at which the passer is at lab x = 2.5 m
  // A camera turning to follow the walker (a handheld phone), approximated in the image: every
  // frame is translated horizontally by -pan_px_per_s x (t - the trochanter's centre time) (edge
  // pixels repeated), and truth_px with it; truth in metres is unchanged. 0 = a fixed camera.
  double pan_px_per_s = 0.0;
  std::array<int, 3> passer_shirt_rgb = {160, 60, 60}, passer_pants_rgb = {40, 40, 40};
  // Random scenes: the drawn conditions, written into scene.json (null otherwise).
  nlohmann::json scene = nullptr;

  void Check() const;
  bool right_to_left() const { return direction == "rtl"; }
};

struct SynthSummary {
  std::filesystem::path out_dir;
  int frames = 0;
  double render_s = 0.0;            // wall-clock seconds for the whole dataset
  std::uintmax_t clip_bytes = 0;
  std::array<int, kNumLandmarks> hidden_frames{};  // per landmark
  nlohmann::json metadata;          // the content of synth.json
};

// Everything needed to render frames of the dataset defined by `options` (used by
// SynthesizeDataset and by tests that render single frames).
class SynthScene {
 public:
  explicit SynthScene(const SynthOptions& options);
  const SynthOptions& options() const { return options_; }
  const CameraModel& camera() const { return camera_; }
  const cv::Mat& ray_map() const { return ray_map_; }
  const GaitModel& model() const { return model_; }
  const Walk& walk() const { return walk_; }
  const SceneRenderer& renderer() const { return renderer_; }
  const Walk* passer() const { return passer_walk_ ? &*passer_walk_ : nullptr; }
  int frames() const;
  double FrameTime(int frame) const { return frame / static_cast<double>(options_.fps); }
  // Renders frame `frame` (with this scene's noise, blur, occlusion settings).
  FrameTruth RenderFrame(int frame, cv::Mat& out) const;
  // The image translation of the camera pan at clip time t, px (0 for a fixed camera).
  double PanOffsetPx(double t) const;

  static SceneOptions MakeSceneOptions(const SynthOptions& o, const CameraModel& camera);
  static WalkOptions MakeWalkOptions(const SynthOptions& o, const CameraModel& camera);
  static GaitModelOptions MakeGaitOptions(double height_m, double speed_mps);
  // Half the walkway length seen at the walking plane (m, from the image centre to the left or
  // right edge, the nearer of the two) and the clip time the trochanter reaches the centre when
  // the subject enters after `lead_in_s` (lead_in_s >= 0).
  static double HalfViewM(const CameraModel& camera, double centre_x_m);
  static double CentreTimeForLeadIn(const SynthOptions& o, const CameraModel& camera);

 private:
  SynthOptions options_;
  CameraModel camera_;
  cv::Mat ray_map_;
  GaitModel model_;
  Walk walk_;
  SceneRenderer renderer_;
  std::optional<GaitModel> passer_model_;
  std::optional<Walk> passer_walk_;
};

// Renders the whole dataset into `out_dir` (created if needed): clip.mp4, truth_px.csv,
// truth_m.csv, truth_angles.csv, truth_bone_m.csv, truth_bone_angles.csv, forces.csv, subject.yml,
// camera_truth.yml, calib/views/view_NN.png,
// calib/plane.png, calib/plane.yml, synth.json (docs/formats.md). Every file is written
// atomically and synth.json last: a directory holding synth.json is a complete dataset. On
// failure the files written so far are removed. Throws InputError for bad options.
SynthSummary SynthesizeDataset(const SynthOptions& options, const std::filesystem::path& out_dir);

// Segment angles (deg, counter-clockwise from +x of the walking frame) and joint angles from
// near-side landmark positions in the walking frame (docs/conventions.md):
// hat = trochanter->shoulder, thigh = condyle->trochanter, leg = malleolus->condyle,
// foot = heel->metatarsal; hip flexion = thigh - hat, knee flexion = thigh - leg,
// ankle dorsiflexion = foot - leg + 90.
struct TruthAngles {
  double hip_flexion_deg, knee_flexion_deg, ankle_dorsiflexion_deg;
  double hat_deg, thigh_deg, leg_deg, foot_deg;
};
TruthAngles AnglesFromWalkingFrame(const std::array<cv::Point2d, kNumLandmarks>& p);

}  // namespace sagitta::synth

namespace sagitta {
// The dataset entry points under the project namespace (used by the pipeline layer).
using synth::SynthesizeDataset;
using synth::SynthOptions;
using synth::SynthSummary;
}  // namespace sagitta
