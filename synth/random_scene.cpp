#include "synth/random_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace sagitta::synth {
namespace {

// splitmix64: the same stream on every platform (std distributions are implementation-defined).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed * 0x2545F4914F6CDD1DULL + 0xA0761D6478BD642FULL) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(Next() >> 11) / 9007199254740992.0; }
  int Int(int lo, int hi) { return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  template <typename T, std::size_t N>
  const T& Pick(const std::array<T, N>& a) { return a[Next() % N]; }

 private:
  std::uint64_t state_;
};

struct Named {
  const char* name;
  std::array<int, 3> rgb;
};

constexpr std::array<std::pair<int, int>, 6> kResolutions = {
    {{640, 480}, {960, 540}, {1280, 720}, {1920, 1080}, {2560, 1440}, {3840, 2160}}};
constexpr std::array<int, 5> kFps = {25, 30, 50, 60, 120};
constexpr std::array<Named, 6> kMarkerColours = {{{"green", {40, 210, 60}},
                                                   {"orange", {255, 140, 0}},
                                                   {"magenta", {230, 40, 160}},
                                                   {"blue", {40, 120, 255}},
                                                   {"yellow", {240, 220, 30}},
                                                   {"red", {220, 30, 30}}}};
// Clothing includes light colours (white and light grey shirts, khaki trousers).
constexpr std::array<Named, 9> kShirts = {{{"blue", {55, 95, 150}},
                                            {"white", {235, 235, 232}},
                                            {"light_grey", {200, 200, 200}},
                                            {"beige", {220, 200, 170}},
                                            {"red", {170, 40, 40}},
                                            {"black", {30, 30, 32}},
                                            {"green", {50, 110, 60}},
                                            {"navy", {30, 35, 70}},
                                            {"yellow", {220, 200, 70}}}};
constexpr std::array<Named, 6> kPants = {{{"dark", {50, 55, 70}},
                                           {"jeans", {60, 80, 120}},
                                           {"black", {25, 25, 28}},
                                           {"khaki", {190, 170, 130}},
                                           {"light_grey", {185, 185, 185}},
                                           {"white", {230, 230, 228}}}};
constexpr std::array<Named, 5> kSkins = {{{"very_light", {255, 220, 190}},
                                           {"light", {230, 180, 140}},
                                           {"medium", {190, 140, 100}},
                                           {"dark", {140, 95, 65}},
                                           {"very_dark", {95, 65, 45}}}};

nlohmann::json Rgb(const std::array<int, 3>& c) { return {c[0], c[1], c[2]}; }

}  // namespace

void RandomSceneLimits::Check() const {
  SAGITTA_CHECK_OPTION(std::isfinite(max_lead_in_s) && max_lead_in_s >= 0.0, "max-lead-in", max_lead_in_s, ">= 0 s");
  SAGITTA_CHECK_OPTION(std::isfinite(max_duration_s) && max_duration_s >= 0.5 && max_duration_s <= 60.0,
                       "max-duration", max_duration_s, "in [0.5, 60] s");
  SAGITTA_CHECK_OPTION(std::isfinite(max_walk_s) && max_walk_s >= 0.5 && max_walk_s <= 60.0, "max-walk",
                       max_walk_s, "in [0.5, 60] s");
  SAGITTA_CHECK_OPTION(max_height_px >= 480, "max-height", max_height_px, ">= 480 px");
}

SynthOptions RandomSceneOptions(std::uint64_t seed, const RandomSceneLimits& limits) {
  limits.Check();
  using R = RandomSceneRanges;
  Draw d(seed);
  SynthOptions o;
  o.seed = seed;
  o.calibration_images = false;
  o.whole_frame_blur = true;
  nlohmann::json j;
  j["random_scene_seed"] = seed;

  // Image.
  std::size_t ri = d.Next() % kResolutions.size();
  const std::pair<int, int> drawn_res = kResolutions[ri];
  while (ri > 0 && kResolutions[ri].second > limits.max_height_px) --ri;  // the next smaller one
  const std::pair<int, int> res = kResolutions[ri];
  o.width = res.first;
  o.height = res.second;
  o.fps = d.Pick(kFps);
  o.crf = d.Int(R::kCrfMin, R::kCrfMax);
  o.noise = d.Uniform(R::kNoiseMin, R::kNoiseMax);
  o.gain = d.Uniform(R::kGainMin, R::kGainMax);
  o.white_balance_rgb = {d.Uniform(R::kWhiteBalanceMin, R::kWhiteBalanceMax), 1.0,
                         d.Uniform(R::kWhiteBalanceMin, R::kWhiteBalanceMax)};
  o.exposure_s = std::min(d.Uniform(R::kExposureMinS, R::kExposureMaxS), 1.0 / o.fps);

  // Markers.
  o.marker_size_mm = d.Uniform(R::kMarkerMinMm, R::kMarkerMaxMm);
  const int look = d.Int(0, 2);
  o.marker = look == 0 ? "matte" : look == 1 ? "retro" : "color";
  const Named& mc = d.Pick(kMarkerColours);
  if (o.marker == "color") o.marker_rgb = mc.rgb;

  // Subject.
  o.subject_height_m = d.Uniform(R::kHeightMinM, R::kHeightMaxM);
  o.speed_mps = d.Uniform(R::kSpeedMinMps, R::kSpeedMaxMps);
  o.direction = d.Chance(0.5) ? "ltr" : "rtl";
  o.occlusion = d.Chance(0.8);
  const Named& shirt = d.Pick(kShirts);
  const Named& pants = d.Pick(kPants);
  const Named& skin = d.Pick(kSkins);
  o.shirt_rgb = shirt.rgb;
  o.pants_rgb = pants.rgb;
  o.skin_rgb = skin.rgb;

  // Camera: the subject spans a drawn fraction of the image height (the synth camera's vertical
  // field is height / fx = 9/16 rad-ish: view height = 0.5625 distance at the walking plane).
  const double fraction = d.Uniform(R::kFrameFractionMin, R::kFrameFractionMax);
  o.framing.distance_m = std::clamp(o.subject_height_m / (fraction * 9.0 / 16.0), R::kDistanceMinM, R::kDistanceMaxM);
  o.framing.centre_y_m = o.subject_height_m * d.Uniform(0.45, 0.6);
  o.framing.pitch_deg = d.Uniform(R::kPitchMinDeg, R::kPitchMaxDeg);
  o.framing.yaw_deg = d.Uniform(-R::kYawMaxDeg, R::kYawMaxDeg);
  o.framing.roll_deg = d.Uniform(-R::kRollMaxDeg, R::kRollMaxDeg);

  // Timing: lead-in, then the subject crosses the view.
  const double lead_in_drawn = d.Uniform(0.0, R::kLeadInMaxS);
  o.lead_in_s = std::min(lead_in_drawn, limits.max_lead_in_s);
  const CameraModel cam = MakeSynthCamera(o.width, o.height, o.framing);
  const double half_view = SynthScene::HalfViewM(cam, o.framing.centre_x_m);
  const double centre_t = SynthScene::CentreTimeForLeadIn(o, cam);
  const double reach = 0.45 * o.subject_height_m / 1.56;
  const double full = centre_t + (half_view + reach) / o.speed_mps + 0.3;
  o.duration_s = std::min({full, limits.max_duration_s, o.lead_in_s + limits.max_walk_s, 60.0});

  // Distractors: the classic ball (half the scenes), a lamp, stickers, a reflective strip; on
  // the back wall (z = -2.5 m) within the part of it in view.
  o.distractor_ball = d.Chance(0.5);
  const double wall_half = half_view * (o.framing.distance_m + 2.5) / o.framing.distance_m;
  const double cx = o.framing.centre_x_m;
  nlohmann::json dj = nlohmann::json::array();
  auto add = [&](Distractor::Kind kind, cv::Point3d at, double size, double length, std::array<int, 3> rgb) {
    Distractor x;
    x.kind = kind;
    x.lab = at;
    x.size_m = size;
    x.length_m = length;
    x.bgr = cv::Vec3b(uchar(rgb[2]), uchar(rgb[1]), uchar(rgb[0]));
    o.distractors.push_back(x);
    dj.push_back({{"kind", DistractorKindName(kind)}, {"lab_m", {at.x, at.y, at.z}}, {"size_m", size},
                  {"length_m", length}, {"rgb", Rgb(rgb)}});
  };
  if (d.Chance(0.5)) {
    add(Distractor::Kind::kLamp, {cx + d.Uniform(-0.8, 0.8) * wall_half, d.Uniform(1.5, 2.2), -2.5},
        d.Uniform(0.08, 0.2), 0.0, {255, 245, 225});
  }
  const int stickers = d.Int(0, 4);
  for (int i = 0; i < stickers; ++i) {
    const std::array<int, 3> rgb = d.Chance(0.5) ? std::array<int, 3>{245, 245, 245} : mc.rgb;
    add(Distractor::Kind::kSticker, {cx + d.Uniform(-0.9, 0.9) * wall_half, d.Uniform(0.2, 1.6), -2.5},
        d.Uniform(0.015, 0.035), 0.0, rgb);
  }
  if (d.Chance(0.5)) {
    add(Distractor::Kind::kStrip, {cx + d.Uniform(-0.5, 0.5) * wall_half, d.Uniform(0.3, 1.2), -2.5},
        d.Uniform(0.02, 0.05), d.Uniform(1.0, 3.0), {245, 245, 240});
  }

  // A second, unmarked person crossing behind while the subject is in view.
  o.passer = d.Chance(0.6);
  o.passer_height_m = d.Uniform(1.5, 1.95);
  o.passer_speed_mps = d.Uniform(1.0, 1.6);
  o.passer_z_m = d.Uniform(-1.8, -0.8);
  o.passer_right_to_left = d.Chance(0.5);
  o.passer_centre_time_s = std::max(0.0, centre_t + d.Uniform(-1.0, 1.0));
  const Named& p_shirt = d.Pick(kShirts);
  const Named& p_pants = d.Pick(kPants);
  o.passer_shirt_rgb = p_shirt.rgb;
  o.passer_pants_rgb = p_pants.rgb;

  j["image"] = {{"width", o.width}, {"height", o.height}, {"drawn_resolution", {drawn_res.first, drawn_res.second}},
                {"fps", o.fps}, {"crf", o.crf}, {"noise", o.noise}, {"gain", o.gain},
                {"white_balance_rgb", {o.white_balance_rgb[0], o.white_balance_rgb[1], o.white_balance_rgb[2]}},
                {"exposure_s", o.exposure_s}, {"whole_frame_motion_blur", true}};
  j["markers"] = {{"diameter_mm", o.marker_size_mm}, {"look", o.marker},
                  {"rgb", o.marker == "color" ? Rgb(o.marker_rgb) : nlohmann::json(nullptr)},
                  {"colour_name", o.marker == "color" ? mc.name : ""}};
  j["subject"] = {{"height_m", o.subject_height_m}, {"speed_mps", o.speed_mps}, {"direction", o.direction},
                  {"near_arm_in_front", o.occlusion}, {"shirt", shirt.name}, {"pants", pants.name},
                  {"skin", skin.name}, {"shirt_rgb", Rgb(o.shirt_rgb)}, {"pants_rgb", Rgb(o.pants_rgb)},
                  {"skin_rgb", Rgb(o.skin_rgb)}};
  j["camera"] = {{"subject_fraction_of_height", fraction}, {"distance_m", o.framing.distance_m},
                 {"aim_height_m", o.framing.centre_y_m}, {"pitch_deg", o.framing.pitch_deg},
                 {"yaw_deg", o.framing.yaw_deg}, {"roll_deg", o.framing.roll_deg},
                 {"half_view_m", half_view}};
  j["timing"] = {{"lead_in_drawn_s", lead_in_drawn}, {"lead_in_s", o.lead_in_s},
                 {"full_duration_s", full}, {"duration_s", o.duration_s},
                 {"cut", o.duration_s < full}};
  j["distractors"] = {{"ball", o.distractor_ball}, {"static", dj}};
  j["passer"] = o.passer ? nlohmann::json{{"height_m", o.passer_height_m}, {"speed_mps", o.passer_speed_mps},
                                          {"z_m", o.passer_z_m},
                                          {"direction", o.passer_right_to_left ? "rtl" : "ltr"},
                                          {"at_centre_s", o.passer_centre_time_s},
                                          {"shirt", p_shirt.name}, {"pants", p_pants.name}}
                         : nlohmann::json(nullptr);
  j["limits"] = {{"max_lead_in_s", limits.max_lead_in_s}, {"max_duration_s", limits.max_duration_s},
                 {"max_walk_s", limits.max_walk_s}, {"max_height_px", limits.max_height_px}};
  o.scene = j;
  o.Check();
  return o;
}

}  // namespace sagitta::synth
