// `sagitta synth`: a synthetic side-view walking dataset with ground truth (docs/synth.md).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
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
  int fps = 25;                     // frame rate: 25, 30, 50 or 60
  double duration_s = 4.0;          // clip length, s, in (0, 60]
  std::string direction = "ltr";    // walking direction in the image: "ltr" or "rtl"
  std::string marker = "white";     // "white" (retro-reflective look) or "color"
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
  int frames() const;
  double FrameTime(int frame) const { return frame / static_cast<double>(options_.fps); }
  // Renders frame `frame` (with this scene's noise, blur, occlusion settings).
  FrameTruth RenderFrame(int frame, cv::Mat& out) const { return renderer_.Render(walk_, FrameTime(frame), frame, out); }

  static SceneOptions MakeSceneOptions(const SynthOptions& o, const CameraModel& camera);
  static WalkOptions MakeWalkOptions(const SynthOptions& o);

 private:
  SynthOptions options_;
  CameraModel camera_;
  cv::Mat ray_map_;
  GaitModel model_;
  Walk walk_;
  SceneRenderer renderer_;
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
