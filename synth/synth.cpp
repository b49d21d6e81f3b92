#include "synth/synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "core/subject.h"
#include "core/video_encoder.h"
#include "synth/checkerboard.h"
#include "synth/grf.h"

namespace sagitta::synth {
namespace fs = std::filesystem;
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kSubjectMassKg = 56.7;  // implied by Winter's tables (testdata/winter/README.md)
constexpr double kSubjectHeightM = 1.56;
// The walking-plane calibration board (calib/plane.png): 9x6 inner corners of 0.12 m squares,
// top-left inner corner at this lab position.
constexpr double kPlaneSquareM = 0.12;
constexpr double kPlaneOriginX = 2.02, kPlaneOriginY = 1.10;
constexpr double kViewSquareM = 0.04;  // the intrinsics views' board

// Run-length intervals [first, last] (frame numbers, inclusive) where flag[i] is true.
nlohmann::json Intervals(const std::vector<bool>& flag) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < flag.size();) {
    if (!flag[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < flag.size() && flag[j + 1]) ++j;
    out.push_back({static_cast<long>(i), static_cast<long>(j)});
    i = j + 1;
  }
  return out;
}

double Round6(double v) { return std::round(v * 1e6) / 1e6; }

}  // namespace

void SynthOptions::Check() const {
  SAGITTA_CHECK_OPTION(width >= 320 && width <= 3840, "width", width, "in [320, 3840] px");
  SAGITTA_CHECK_OPTION(height >= 240 && height <= 2160, "height", height, "in [240, 2160] px");
  SAGITTA_CHECK_OPTION(width % 2 == 0 && height % 2 == 0, "width x height", Cat(width, "x", height),
                       "even (H.264 4:2:0)");
  SAGITTA_CHECK_OPTION(std::isfinite(pan_px_per_s) && std::abs(pan_px_per_s) <= 2000, "pan_px_per_s",
                       pan_px_per_s, "in [-2000, 2000] px/s");
  SAGITTA_CHECK_OPTION(fps == 25 || fps == 30 || fps == 50 || fps == 60 || fps == 120, "fps", fps,
                       "one of 25, 30, 50, 60, 120");
  SAGITTA_CHECK_OPTION(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 60.0, "duration",
                       duration_s, "in (0, 60] s");
  SAGITTA_CHECK_OPTION(std::lround(duration_s * fps) >= 1, "duration", duration_s, ">= one frame");
  SAGITTA_CHECK_OPTION(direction == "ltr" || direction == "rtl", "direction", direction, "ltr or rtl");
  SAGITTA_CHECK_OPTION(marker == "white" || marker == "matte" || marker == "retro" || marker == "color", "marker",
                       marker, "white, matte, retro or color");
  for (int c : marker_rgb) {
    SAGITTA_CHECK_OPTION(c >= 0 && c <= 255, "marker-color", Cat(marker_rgb[0], ",", marker_rgb[1], ",", marker_rgb[2]),
                         "R,G,B with each in [0, 255]");
  }
  SAGITTA_CHECK_OPTION(std::isfinite(marker_size_mm) && marker_size_mm >= 5.0 && marker_size_mm <= 60.0,
                       "marker-size-mm", marker_size_mm, "in [5, 60] mm");
  SAGITTA_CHECK_OPTION(std::isfinite(marker_size_px) && (marker_size_px == 0.0 || (marker_size_px >= 2.0 && marker_size_px <= 60.0)),
                       "marker-size-px", marker_size_px, "0 (use mm) or in [2, 60] px");
  SAGITTA_CHECK_OPTION(std::isfinite(noise) && noise >= 0.0 && noise <= 30.0, "noise", noise, "in [0, 30]");
  SAGITTA_CHECK_OPTION(std::isfinite(exposure_s) && exposure_s >= 0.0 && exposure_s <= 1.0 / fps + 1e-12,
                       "exposure", exposure_s, "in [0, 1/fps] s");
  SAGITTA_CHECK_OPTION(std::isfinite(marker_blur_px) && marker_blur_px >= 0.0 && marker_blur_px <= 3.0,
                       "marker-blur-px", marker_blur_px, "in [0, 3] px");
  SAGITTA_CHECK_OPTION(crf >= 0 && crf <= 51, "crf", crf, "in [0, 51]");
  SAGITTA_CHECK_OPTION(std::count(landmarks.begin(), landmarks.end(), true) >= 1, "landmarks", "(none)",
                       "at least one landmark");
  SAGITTA_CHECK_OPTION(skin_artefact == "none" || skin_artefact == "small" || skin_artefact == "realistic",
                       "skin-artefact", skin_artefact, "none, small or realistic");
  SAGITTA_CHECK_OPTION(plate_force == "motion_band" || plate_force == "as_measured", "plate-force", plate_force,
                       "motion_band or as_measured");
  SAGITTA_CHECK_OPTION(std::isfinite(gain) && gain >= 0.2 && gain <= 3.0, "gain", gain, "in [0.2, 3]");
  for (double w : white_balance_rgb) {
    SAGITTA_CHECK_OPTION(std::isfinite(w) && w >= 0.5 && w <= 2.0, "white_balance", w, "each in [0.5, 2]");
  }
  SAGITTA_CHECK_OPTION(std::isfinite(subject_height_m) && subject_height_m >= 1.0 && subject_height_m <= 2.1,
                       "subject_height", subject_height_m, "in [1.0, 2.1] m");
  SAGITTA_CHECK_OPTION(std::isfinite(speed_mps) && (speed_mps == 0.0 || (speed_mps >= 0.5 && speed_mps <= 2.5)),
                       "speed", speed_mps, "0 (Winter's) or in [0.5, 2.5] m/s");
  SAGITTA_CHECK_OPTION(std::isfinite(lead_in_s) && lead_in_s <= 40.0, "lead_in", lead_in_s, "<= 40 s (< 0: none)");
  SAGITTA_CHECK_OPTION(std::isfinite(framing.distance_m) && framing.distance_m >= 1.5 && framing.distance_m <= 15.0,
                       "camera distance", framing.distance_m, "in [1.5, 15] m");
  SAGITTA_CHECK_OPTION(std::abs(framing.pitch_deg) <= 20 && std::abs(framing.yaw_deg) <= 20 && std::abs(framing.roll_deg) <= 10,
                       "camera tilt", Cat(framing.yaw_deg, ",", framing.pitch_deg, ",", framing.roll_deg),
                       "|yaw|, |pitch| <= 20 deg, |roll| <= 10 deg");
  if (passer) {
    SAGITTA_CHECK_OPTION(passer_height_m >= 1.0 && passer_height_m <= 2.1, "passer_height", passer_height_m, "in [1, 2.1] m");
    SAGITTA_CHECK_OPTION(passer_speed_mps >= 0.5 && passer_speed_mps <= 2.5, "passer_speed", passer_speed_mps, "in [0.5, 2.5] m/s");
    SAGITTA_CHECK_OPTION(passer_z_m < -0.4 && passer_z_m > -2.3, "passer_z", passer_z_m, "in (-2.3, -0.4) m");
  }
}

GaitModelOptions SynthScene::MakeGaitOptions(double height_m, double speed_mps) {
  GaitModelOptions g;
  g.size_scale = height_m / kSubjectHeightM;
  if (speed_mps > 0.0) {
    // Winter's speed scales with size over time: v = v_winter * size / time.
    static const double v_winter = GaitModel().speed_mps();
    g.time_scale = g.size_scale * v_winter / speed_mps;
  }
  return g;
}

double SynthScene::HalfViewM(const CameraModel& camera, double centre_x_m) {
  // Image-edge pixels at the principal point's row, back-projected onto the walking plane.
  const double cy = camera.camera_matrix(1, 2);
  std::vector<cv::Point2d> px = {{0.0, cy}, {camera.width - 1.0, cy}}, ray;
  cv::undistortPoints(px, ray, cv::Mat(camera.camera_matrix), cv::Mat(camera.distortion));
  const cv::Matx33d rt = camera.R().t();
  const cv::Vec3d c = camera.CentreLab();
  double half = 1e9;
  for (const auto& r : ray) {
    const cv::Vec3d dir = rt * cv::Vec3d(r.x, r.y, 1.0);
    if (std::abs(dir[2]) < 1e-12) continue;
    const double x = c[0] - c[2] / dir[2] * dir[0];
    half = std::min(half, std::abs(x - centre_x_m));
  }
  return half;
}

double SynthScene::PanOffsetPx(double t) const {
  return options_.pan_px_per_s == 0.0 ? 0.0 : -options_.pan_px_per_s * (t - walk_.centre_time_s());
}

FrameTruth SynthScene::RenderFrame(int frame, cv::Mat& out) const {
  const double t = FrameTime(frame);
  FrameTruth truth = renderer_.Render(walk_, t, frame, out, passer());
  const double dx = PanOffsetPx(t);
  if (dx == 0.0) return truth;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, 0);
  cv::Mat moved;
  cv::warpAffine(out, moved, shift, out.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  out = moved;
  for (int i = 0; i < kNumLandmarks; ++i) {
    truth.px[i].x += dx;
    const double r = truth.radius_px[i];
    // A marker moved out of the image: hidden (the renderer judged it inside).
    const double x = truth.px[i].x;
    if (x < -r || x > out.cols - 1 + r) {
      truth.covered[i] = 1.0;
      truth.visible[i] = false;
    } else if (x < r || x > out.cols - 1 - r) {
      truth.covered[i] = std::max(truth.covered[i], 0.5);
      truth.visible[i] = false;
    }
  }
  return truth;
}

double SynthScene::CentreTimeForLeadIn(const SynthOptions& o, const CameraModel& camera) {
  const GaitModel model(MakeGaitOptions(o.subject_height_m, o.speed_mps));
  // The body reaches ~0.45 m (scaled) ahead of the trochanter (swing foot, arm).
  const double reach = 0.45 * o.subject_height_m / kSubjectHeightM;
  return o.lead_in_s + (HalfViewM(camera, WalkOptions{}.centre_x_m) + reach) / model.speed_mps();
}

WalkOptions SynthScene::MakeWalkOptions(const SynthOptions& o, const CameraModel& camera) {
  WalkOptions w;
  const double sz = o.subject_height_m / kSubjectHeightM;
  w.shoulder_from_trochanter_m *= sz;
  w.far_side_z_m *= sz;
  w.near_arm_z_m *= sz;
  if (o.lead_in_s >= 0.0) w.centre_time_s = CentreTimeForLeadIn(o, camera);
  w.right_to_left = o.right_to_left();
  w.duration_s = o.duration_s;
  // A seed-dependent start phase within +-0.12 s (seed 1 -> 0): variety between clips.
  const std::uint64_t h = (o.seed - 1) * 0x9E3779B97F4A7C15ULL;
  w.phase_jitter_s = o.seed == 1 ? 0.0 : (static_cast<double>(h >> 40) / double(1ULL << 24) - 0.5) * 0.24;
  w.skin_artefact = ParseArtefact(o.skin_artefact);
  w.artefact_seed = o.seed;
  return w;
}

SceneOptions SynthScene::MakeSceneOptions(const SynthOptions& o, const CameraModel& camera) {
  SceneOptions s;
  if (o.marker == "color") {
    s.marker_bgr = cv::Vec3b(uchar(o.marker_rgb[2]), uchar(o.marker_rgb[1]), uchar(o.marker_rgb[0]));
  }
  s.marker_diameter_m = o.marker_size_mm / 1000.0;
  if (o.marker_size_px > 0.0) {
    const FramingOptions& framing = o.framing;
    s.marker_diameter_m =
        o.marker_size_px / camera.PixelsPerMetre(cv::Point3d(framing.centre_x_m, framing.centre_y_m, 0.0));
  }
  s.marker_blur_px = o.marker_blur_px;
  s.exposure_s = o.exposure_s;
  s.noise_sigma = o.noise;
  s.occlusion = o.occlusion;
  s.seed = o.seed;
  s.landmarks = o.landmarks;
  s.extra_markers = o.extra_markers;
  if (o.marker == "matte") {
    s.marker_look = MarkerLook::kMatte;
    s.marker_bgr = cv::Vec3b(225, 225, 225);
  } else if (o.marker == "retro") {
    s.marker_look = MarkerLook::kRetro;
    s.marker_bgr = cv::Vec3b(255, 255, 255);
  }
  auto bgr = [](const std::array<int, 3>& rgb) { return cv::Vec3d(rgb[2], rgb[1], rgb[0]); };
  s.shirt_bgr = bgr(o.shirt_rgb);
  s.pants_bgr = bgr(o.pants_rgb);
  s.skin_bgr = bgr(o.skin_rgb);
  s.body_scale = o.subject_height_m / kSubjectHeightM;
  s.gain = o.gain;
  s.white_balance_bgr = {o.white_balance_rgb[2], o.white_balance_rgb[1], o.white_balance_rgb[0]};
  s.distractor_ball = o.distractor_ball;
  s.distractors = o.distractors;
  s.whole_frame_blur = o.whole_frame_blur;
  s.passer_z_m = o.passer_z_m;
  s.passer_scale = o.passer_height_m / kSubjectHeightM;
  s.passer_shirt_bgr = bgr(o.passer_shirt_rgb);
  s.passer_pants_bgr = bgr(o.passer_pants_rgb);
  return s;
}

SynthScene::SynthScene(const SynthOptions& options)
    : options_((options.Check(), options)),
      camera_(MakeSynthCamera(options.width, options.height, options.framing)),
      ray_map_(UndistortedRayMap(camera_)),
      model_(MakeGaitOptions(options.subject_height_m, options.speed_mps)),
      walk_(model_, MakeWalkOptions(options, camera_)),
      renderer_(camera_, ray_map_, MakeSceneOptions(options, camera_)) {
  if (options.passer) {
    passer_model_.emplace(MakeGaitOptions(options.passer_height_m, options.passer_speed_mps));
    WalkOptions w;
    const double sz = options.passer_height_m / kSubjectHeightM;
    w.shoulder_from_trochanter_m *= sz;
    w.far_side_z_m *= sz;
    w.near_arm_z_m *= sz;
    w.right_to_left = options.passer_right_to_left;
    w.duration_s = options.duration_s;
    w.centre_time_s = std::max(0.0, options.passer_centre_time_s);
    w.skin_artefact = WalkOptions::Artefact::kNone;
    passer_walk_.emplace(*passer_model_, w);
  }
}

int SynthScene::frames() const { return static_cast<int>(std::lround(options_.duration_s * options_.fps)); }

TruthAngles AnglesFromWalkingFrame(const std::array<cv::Point2d, kNumLandmarks>& p) {
  auto ang = [&](Landmark from, Landmark to) {
    const cv::Point2d d = p[LandmarkIndex(to)] - p[LandmarkIndex(from)];
    return std::atan2(d.y, d.x) * kRadToDeg;
  };
  TruthAngles a{};
  a.hat_deg = ang(Landmark::kTrochanter, Landmark::kShoulder);
  a.thigh_deg = ang(Landmark::kCondyle, Landmark::kTrochanter);
  a.leg_deg = ang(Landmark::kMalleolus, Landmark::kCondyle);
  a.foot_deg = ang(Landmark::kHeel, Landmark::kMetatarsal);
  a.hip_flexion_deg = a.thigh_deg - a.hat_deg;
  a.knee_flexion_deg = a.thigh_deg - a.leg_deg;
  a.ankle_dorsiflexion_deg = a.foot_deg - a.leg_deg + 90.0;
  return a;
}

SynthSummary SynthesizeDataset(const SynthOptions& options, const fs::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  EnsureDirectory(out_dir);
  const fs::path json_path = out_dir / "synth.json";
  std::error_code ec;
  fs::remove(json_path, ec);  // an old marker of completeness must not survive a failed re-run

  std::vector<fs::path> written;
  auto track = [&](const fs::path& p) {
    written.push_back(p);
    return p;
  };
  SynthSummary summary;
  summary.out_dir = out_dir;
  try {
    const SynthScene scene(options);
    const CameraModel& cam = scene.camera();
    const Walk& walk = scene.walk();
    const int n = scene.frames();
    summary.frames = n;

    // --- the clip and per-frame truth ---------------------------------------------------------
    std::vector<FrameTruth> truth(n);
    std::vector<double> times(n);
    std::vector<long long> frame_numbers(n);
    VideoEncoderOptions enc;
    enc.width = options.width;
    enc.height = options.height;
    enc.fps = options.fps;
    enc.crf = options.crf;
    enc.gop = 2 * options.fps;
    AtomicWriteWith(track(out_dir / "clip.mp4"), [&](const std::string& tmp) {
      VideoEncoder encoder(tmp, enc);
      cv::Mat frame;
      for (int f = 0; f < n; ++f) {
        times[f] = scene.FrameTime(f);
        frame_numbers[f] = f;
        truth[f] = scene.RenderFrame(f, frame);
        encoder.Write(frame.ptr(), frame.step);
      }
      encoder.Finish();
      return true;
    });
    summary.clip_bytes = fs::file_size(out_dir / "clip.mp4");

    TimeSeries px(times, frame_numbers), m(times, frame_numbers), angles(times, frame_numbers);
    TimeSeries bone_m(times, frame_numbers), bone_angles(times, frame_numbers);
    std::array<std::vector<bool>, kNumLandmarks> hidden, arm_hidden;
    std::vector<TruthAngles> ang(n), bone_ang(n);
    std::array<std::vector<double>, kNumLandmarks> mx, my, bx, by;
    for (int f = 0; f < n; ++f) {
      std::array<cv::Point2d, kNumLandmarks> walking, walking_bone;
      for (const auto l : kAllLandmarks) {
        const int i = LandmarkIndex(l);
        const cv::Point3d p = walk.Landmark(l, times[f]);
        mx[i].push_back(p.x);
        my[i].push_back(p.y);
        walking[i] = {walk.Mirror() * p.x, p.y};
        const cv::Point3d b = walk.BoneLandmark(l, times[f]);
        bx[i].push_back(b.x);
        by[i].push_back(b.y);
        walking_bone[i] = {walk.Mirror() * b.x, b.y};
      }
      ang[f] = AnglesFromWalkingFrame(walking);
      bone_ang[f] = AnglesFromWalkingFrame(walking_bone);
    }
    for (const auto l : kAllLandmarks) {
      const int i = LandmarkIndex(l);
      std::vector<double> x(n), y(n), vis(n), cov(n), streak(n);
      hidden[i].resize(n);
      arm_hidden[i].resize(n);
      for (int f = 0; f < n; ++f) {
        x[f] = truth[f].px[i].x;
        y[f] = truth[f].px[i].y;
        vis[f] = truth[f].visible[i] ? 1.0 : 0.0;
        cov[f] = Round6(truth[f].covered[i]);
        streak[f] = Round6(truth[f].streak_px[i]);
        hidden[i][f] = !truth[f].visible[i];
        arm_hidden[i][f] = truth[f].arm_covered[i] > SceneOptions{}.hidden_fraction;
        if (hidden[i][f]) ++summary.hidden_frames[i];
      }
      const std::string name(LandmarkName(l));
      if (options.landmarks[i]) {  // a marker subset: truth of the markers drawn only
        px.AddColumn(LandmarkColumnX(l, "px"), x);
        px.AddColumn(LandmarkColumnY(l, "px"), y);
        px.AddColumn(name + "_visible", vis);
        px.AddColumn(name + "_covered", cov);
        px.AddColumn(name + "_streak_px", streak);
      }
      m.AddColumn(LandmarkColumnX(l, "m"), mx[i]);
      m.AddColumn(LandmarkColumnY(l, "m"), my[i]);
      bone_m.AddColumn(LandmarkColumnX(l, "m"), bx[i]);
      bone_m.AddColumn(LandmarkColumnY(l, "m"), by[i]);
    }
    auto angle_columns = [&](const std::vector<TruthAngles>& src, TimeSeries& dst) {
      auto column = [&](const char* name, double TruthAngles::*field) {
        std::vector<double> v(n);
        for (int f = 0; f < n; ++f) v[f] = src[f].*field;
        dst.AddColumn(name, v);
      };
      column("hip_flexion_deg", &TruthAngles::hip_flexion_deg);
      column("knee_flexion_deg", &TruthAngles::knee_flexion_deg);
      column("ankle_dorsiflexion_deg", &TruthAngles::ankle_dorsiflexion_deg);
      column("hat_angle_deg", &TruthAngles::hat_deg);
      column("thigh_angle_deg", &TruthAngles::thigh_deg);
      column("leg_angle_deg", &TruthAngles::leg_deg);
      column("foot_angle_deg", &TruthAngles::foot_deg);
    };
    angle_columns(ang, angles);
    angle_columns(bone_ang, bone_angles);
    CsvWriteOptions precise;
    precise.significant_digits = 12;
    WriteTimeSeriesCsv(track(out_dir / "truth_px.csv"), px, precise);
    WriteTimeSeriesCsv(track(out_dir / "truth_m.csv"), m, precise);
    WriteTimeSeriesCsv(track(out_dir / "truth_angles.csv"), angles, precise);
    WriteTimeSeriesCsv(track(out_dir / "truth_bone_m.csv"), bone_m, precise);
    WriteTimeSeriesCsv(track(out_dir / "truth_bone_angles.csv"), bone_angles, precise);

    // --- forces, subject, camera --------------------------------------------------------------
    // Another subject height: mass by a constant body-mass index (m ~ H^2), forces by weight.
    const double size = options.subject_height_m / kSubjectHeightM;
    ForcesOptions fo;
    fo.duration_s = options.duration_s;
    fo.force_scale = size * size;
    fo.match_motion_band = options.plate_force == "motion_band";
    WriteTimeSeriesCsv(track(out_dir / "forces.csv"), MakePlateForces(walk, fo));
    Subject subject;
    subject.mass_kg = kSubjectMassKg * size * size;
    subject.height_m = options.subject_height_m;
    WriteSubjectYaml(track(out_dir / "subject.yml"), subject);
    WriteCameraYaml(track(out_dir / "camera_truth.yml"), cam);

    // --- calibration images -------------------------------------------------------------------
    nlohmann::json calib = nullptr;
    if (options.calibration_images) {
      EnsureDirectory(out_dir / "calib" / "views");
      BoardSpec view_board;
      view_board.square_m = kViewSquareM;
      const auto poses = CalibrationViewPoses(cam, scene.ray_map(), view_board);
      cv::Mat img;
      const std::vector<int> png = {cv::IMWRITE_PNG_COMPRESSION, 3};
      for (std::size_t i = 0; i < poses.size(); ++i) {
        scene.renderer().background().copyTo(img);
        RenderBoard(cam, scene.ray_map(), view_board, poses[i].r, poses[i].t, img);
        scene.renderer().AddNoise(img, 1000000 + i);
        const fs::path p = out_dir / "calib" / "views" / Cat("view_", i < 9 ? "0" : "", i + 1, ".png");
        AtomicWriteWith(track(p), [&](const std::string& tmp) { return cv::imwrite(tmp, img, png); });
      }
      BoardSpec plane_board;
      plane_board.square_m = kPlaneSquareM;
      // Board frame -> lab: rows along +x, columns along -y, origin at the top-left inner corner.
      const cv::Matx33d r_lab_board(1, 0, 0, 0, -1, 0, 0, 0, -1);
      const cv::Vec3d origin(kPlaneOriginX, kPlaneOriginY, 0.0);
      const cv::Matx33d r_cam_lab = cam.R();
      scene.renderer().background().copyTo(img);
      RenderBoard(cam, scene.ray_map(), plane_board, r_cam_lab * r_lab_board, r_cam_lab * origin + cam.tvec, img);
      scene.renderer().AddNoise(img, 2000000);
      AtomicWriteWith(track(out_dir / "calib" / "plane.png"),
                      [&](const std::string& tmp) { return cv::imwrite(tmp, img, png); });
      AtomicWriteFile(track(out_dir / "calib" / "plane.yml"),
                      Cat("# Board held in the walking plane (z = 0) in plane.png; lab frame, metres.\n",
                          "# Rows of inner corners run along lab +x (image right), columns along lab -y.\n",
                          "board: ", plane_board.cols, "x", plane_board.rows, "\n", "square_m: ", kPlaneSquareM,
                          "\n", "origin_m: [", kPlaneOriginX, ", ", kPlaneOriginY, "]\n"));
      calib = {{"views", {{"count", poses.size()}, {"board", "9x6"}, {"square_m", kViewSquareM},
                          {"path", "calib/views/view_NN.png"}}},
               {"plane", {{"board", "9x6"}, {"square_m", kPlaneSquareM},
                          {"origin_m", {kPlaneOriginX, kPlaneOriginY}}, {"path", "calib/plane.png"}}}};
    }

    // --- synth.json (last: its presence marks a complete dataset) ----------------------------
    nlohmann::json occl = nlohmann::json::object(), hid = nlohmann::json::object();
    for (const auto l : kAllLandmarks) {
      if (!options.landmarks[LandmarkIndex(l)]) continue;
      occl[std::string(LandmarkName(l))] = Intervals(arm_hidden[LandmarkIndex(l)]);
      hid[std::string(LandmarkName(l))] = Intervals(hidden[LandmarkIndex(l)]);
    }
    const GaitModel& model = scene.model();
    const SceneOptions so = SynthScene::MakeSceneOptions(options, cam);
    const FramingOptions& framing = options.framing;
    const cv::Vec3d c = cam.CentreLab();
    nlohmann::json landmark_list = nlohmann::json::array();
    for (const auto l : kAllLandmarks)
      if (options.landmarks[LandmarkIndex(l)]) landmark_list.push_back(std::string(LandmarkName(l)));
    nlohmann::json j;
    j["generator"] = Cat("sagitta synth ", SAGITTA_VERSION);
    j["options"] = {{"width", options.width}, {"height", options.height}, {"fps", options.fps},
                    {"duration_s", options.duration_s}, {"direction", options.direction},
                    {"marker", options.marker}, {"marker_rgb", options.marker_rgb},
                    {"marker_size_mm", options.marker_size_mm}, {"marker_size_px", options.marker_size_px},
                    {"noise", options.noise}, {"occlusion", options.occlusion}, {"seed", options.seed},
                    {"exposure_s", options.exposure_s}, {"marker_blur_px", options.marker_blur_px},
                    {"crf", options.crf}, {"calibration_images", options.calibration_images},
                    {"skin_artefact", options.skin_artefact}, {"plate_force", options.plate_force},
                    {"pan_px_per_s", options.pan_px_per_s},
                    {"landmarks", landmark_list}, {"extra_markers", options.extra_markers}};
    if (options.extra_markers) {
      j["extra_markers"] = {{"markers", {"pelvis_asis", "thigh_cluster", "shank_cluster"}},
                            {"placement", "ASIS: trochanter + (0.09 m anterior, 0.07 m up) x height / 1.56 m; thigh: "
                                          "midway trochanter-condyle; shank: midway condyle-malleolus (skin markers)"},
                            {"truth", "none (not landmarks: a tracker must leave them unlabelled)"}};
    }
    j["seed"] = options.seed;
    j["walking_direction"] = options.right_to_left() ? "right_to_left" : "left_to_right";
    j["frames"] = n;
    j["fps"] = options.fps;
    j["first_frame"] = 0;
    j["frame_time"] = "time_s = frame / fps";
    const SkeletonGeometry& sk = walk.skeleton();
    nlohmann::json artefact = nlohmann::json::object();
    const char* drivers[] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};
    const WalkOptions::Artefact kind = walk.options().skin_artefact;
    const double sc = kind == WalkOptions::Artefact::kNone ? 0.0 : walk.options().skin_artefact_scale;
    for (const auto l : kAllLandmarks) {
      const int k = LandmarkIndex(l);
      if (kind == WalkOptions::Artefact::kRealistic) {
        // axial/normal_peak_m: the peak displacement (largest |skin - bone|) split on u and n.
        const RealisticArtefact& r = RealisticArtefactTable()[k];
        const ArtefactDraw& d = walk.artefact_draws()[k];
        const double pp = sc * d.gain * r.peak_to_peak_m;
        const double dir = (r.direction_deg + d.rotation_deg) * std::numbers::pi / 180.0;
        const double peak = pp * walk.artefact_peak_d(l);
        artefact[std::string(LandmarkName(l))] = {{"segment", r.segment},
                                                  {"driver", drivers[static_cast<int>(r.driver)]},
                                                  {"nominal_peak_to_peak_m", r.peak_to_peak_m},
                                                  {"gain", d.gain},
                                                  {"peak_to_peak_m", pp},
                                                  {"direction_deg", r.direction_deg + d.rotation_deg},
                                                  {"lag_s", d.lag_s},
                                                  {"axial_peak_m", peak * std::cos(dir)},
                                                  {"normal_peak_m", peak * std::sin(dir)}};
      } else {
        const SkinArtefact& a = SkinArtefactTable()[k];
        artefact[std::string(LandmarkName(l))] = {{"segment", a.segment},
                                                  {"driver", drivers[static_cast<int>(a.driver)]},
                                                  {"axial_peak_m", sc * a.axial_m},
                                                  {"normal_peak_m", sc * a.normal_m}};
      }
    }
    j["skeleton"] = {{"model", "rigid chain from the hip (trochanter = Winter's hip marker), segment angles of "
                               "Winter's marker lines, constant lengths = stride medians of the marker distances, "
                               "rigid foot triangle"},
                     {"hat_m", sk.hat_m}, {"thigh_m", sk.thigh_m}, {"leg_m", sk.leg_m},
                     {"heel_m", sk.heel_m}, {"metatarsal_m", sk.metatarsal_m},
                     {"foot_angle_rad", sk.foot_angle_rad},
                     {"files", {"truth_bone_m.csv", "truth_bone_angles.csv"}}};
    const char* artefact_model =
        kind == WalkOptions::Artefact::kRealistic
            ? "marker = bone + gain * peak_to_peak * d(tau - lag) * e; d = (phi - mean phi) / (max phi - min phi) of "
              "the driving joint angle over the stride (peak-to-peak 1, zero mean); e = unit vector at direction_deg "
              "from the segment axis u towards n = u rotated +90 deg (walking frame)"
        : kind == WalkOptions::Artefact::kSmall
            ? "marker = bone + d * (axial * u + normal * n); d = normalised deviation of the driving joint angle from "
              "its stride mean (peak |d| = 1, zero mean); u = segment axis, n = u rotated +90 deg (walking frame)"
            : "none: markers on the bone landmarks";
    j["skin_artefact"] = {{"kind", ArtefactName(kind)}, {"model", artefact_model}, {"markers", artefact}};
    j["motion"] = {{"source", "Winter (2009) Appendix A, Table A.1 raw markers (testdata/winter)"},
                   {"model", "Fourier series per coordinate over the toe-off to toe-off stride (frames 1..70), "
                             "least squares over all 106 frames at tau mod T, shared forward speed; its marker "
                             "lines drive a rigid skeleton (see skeleton), skin markers = bone + skin_artefact"},
                   {"harmonics", GaitModelOptions{}.harmonics},
                   {"stride_period_s", model.period_s()},
                   {"speed_mps", model.speed_mps()},
                   {"stride_length_m", model.period_s() * model.speed_mps()},
                   {"model_time_at_frame0_s", walk.Tau(0.0)},
                   {"far_leg", "near-leg skeleton half a stride earlier, advanced half a stride length; z = -0.18 m, no markers"},
                   {"landmarks", {{"shoulder", "on the hip->ribcage line (see shoulder)"}, {"trochanter", "hip"},
                                  {"condyle", "knee"}, {"malleolus", "ankle"}, {"heel", "heel"},
                                  {"metatarsal", "met5"}}}};
    j["shoulder"] = {{"placement", "trochanter + d * unit(ribcage - trochanter), per frame"},
                     {"distance_from_trochanter_m", walk.options().shoulder_from_trochanter_m},
                     {"reason", "shoulder height ~0.818 H = 1.28 m for H = 1.56 m minus trochanter height ~0.79 m"}};
    j["subject"] = {{"mass_kg", kSubjectMassKg}, {"height_m", kSubjectHeightM}};
    j["camera"] = {{"model", "OpenCV pinhole, distortion k1,k2,p1,p2,k3"},
                   {"fx_px", cam.camera_matrix(0, 0)}, {"fy_px", cam.camera_matrix(1, 1)},
                   {"cx_px", cam.camera_matrix(0, 2)}, {"cy_px", cam.camera_matrix(1, 2)},
                   {"distortion", {cam.distortion(0), cam.distortion(1), cam.distortion(2), cam.distortion(3), cam.distortion(4)}},
                   {"rvec", {cam.rvec[0], cam.rvec[1], cam.rvec[2]}},
                   {"tvec", {cam.tvec[0], cam.tvec[1], cam.tvec[2]}},
                   {"centre_lab_m", {c[0], c[1], c[2]}},
                   {"yaw_pitch_roll_deg", {framing.yaw_deg, framing.pitch_deg, framing.roll_deg}},
                   {"px_per_m_walking_plane_centre",
                    cam.PixelsPerMetre(cv::Point3d(framing.centre_x_m, framing.centre_y_m, 0.0))},
                   {"file", "camera_truth.yml"}};
    j["markers"] = {{"diameter_m", so.marker_diameter_m},
                    {"diameter_px_at_centre",
                     so.marker_diameter_m * cam.PixelsPerMetre(cv::Point3d(framing.centre_x_m, framing.centre_y_m, 0.0))},
                    {"bgr", {so.marker_bgr[0], so.marker_bgr[1], so.marker_bgr[2]}},
                    {"exposure_s", so.exposure_s}, {"blur_px", so.marker_blur_px}};
    j["visibility_rule"] = "a marker is hidden (visible = 0) when more than half of its disc is covered by the "
                           "near arm as rasterised, or lies outside the image; <landmark>_covered is that fraction";
    j["occlusion_intervals"] = occl;
    j["hidden_intervals"] = hid;
    j["force_plate"] = {{"foot", "near"},
                        {"heel_contact_s", walk.plate_heel_contact_s()},
                        {"toe_off_s", walk.plate_toe_off_s()},
                        {"source", "Winter Table A.5 foot_ground_Rx_N, foot_ground_Ry_N, foot_ground_copx_m"},
                        {"model", fo.match_motion_band
                                      ? "motion_band: Winter's stance (frames 28..69 of the stride 1..69) projected onto "
                                        "the motion's Fourier harmonics, then interpolated; heel-strike transient removed, "
                                        "as the band-limited motion has no deceleration to balance it"
                                      : "as_measured: Winter's 70 Hz samples interpolated linearly; heel-strike transient "
                                        "included, balanced by no inertia of the motion"},
                        {"harmonics", model.harmonics()},
                        {"rate_hz", fo.rate_hz}};
    j["distractors"] = {{"ball_lab_m", {scene.renderer().distractor_lab().x, scene.renderer().distractor_lab().y,
                                        scene.renderer().distractor_lab().z}},
                        {"ball_diameter_m", 0.03},
                        {"floor_stripe_z_m", {0.40, 0.45}}};
    j["calibration"] = calib;
    // scene.json: the filming conditions of this clip (drawn ones for --random-scene) and the
    // truth summaries a sweep harness tabulates.
    {
      nlohmann::json sc = options.scene.is_null() ? nlohmann::json::object() : options.scene;
      const double ppm_here = cam.PixelsPerMetre(cv::Point3d(framing.centre_x_m, framing.centre_y_m, 0.0));
      double max_streak = 0.0;
      std::array<double, kNumLandmarks> max_streak_l{};
      int first_all = -1;
      for (int f = 0; f < n; ++f) {
        bool all = true;
        for (int i = 0; i < kNumLandmarks; ++i) {
          if (!options.landmarks[i]) continue;
          if (truth[f].visible[i]) {
            max_streak = std::max(max_streak, truth[f].streak_px[i]);
            max_streak_l[i] = std::max(max_streak_l[i], truth[f].streak_px[i]);
          }
          all = all && truth[f].visible[i];
        }
        if (all && first_all < 0) first_all = f;
      }
      nlohmann::json streaks = nlohmann::json::object();
      for (const auto l : kAllLandmarks)
        if (options.landmarks[LandmarkIndex(l)]) streaks[std::string(LandmarkName(l))] = max_streak_l[LandmarkIndex(l)];
      sc["derived"] = {{"marker_diameter_px", so.marker_diameter_m * ppm_here},
                       {"px_per_m_walking_plane", ppm_here},
                       {"subject_height_px", options.subject_height_m * ppm_here},
                       {"speed_mps", model.speed_mps()},
                       {"stride_period_s", model.period_s()},
                       {"trochanter_at_centre_s", walk.centre_time_s()},
                       {"first_frame_all_visible", first_all},
                       {"max_streak_px", max_streak},  // over visible marker-frames
                       {"max_streak_px_per_landmark", streaks},
                       {"camera_centre_lab_m", {c[0], c[1], c[2]}},
                       {"frames", n},
                       {"duration_s", options.duration_s}};
      WriteJsonFile(track(out_dir / "scene.json"), sc);
    }
    WriteJsonFile(track(json_path), j);
    summary.metadata = j;
  } catch (...) {
    for (const auto& p : written) fs::remove(p, ec);
    throw;
  }
  summary.render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace sagitta::synth
