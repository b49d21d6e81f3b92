// --random-scene (synth/random_scene.h): every drawn condition within the issue's ranges, each
// range's values all reached over 300 seeds, the same seed the same scene, caps honoured; the
// scaled walk has the drawn height and speed; a rendered frame's marker streak has the
// exposure's length and its intensity centroid at the frame-time (mid-exposure) position.
#include "synth/random_scene.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace sagitta::synth {
namespace {

using R = RandomSceneRanges;

TEST(RandomScene, DrawsEveryConditionWithinTheIssuesRanges) {
  std::set<int> fps, heights;
  std::set<std::string> looks;
  double mk_lo = 1e9, mk_hi = 0, ex_lo = 1e9, ex_hi = 0, h_lo = 1e9, h_hi = 0, v_lo = 1e9, v_hi = 0, li_hi = 0;
  int passers = 0, light_shirts = 0, with_distractors = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const SynthOptions o = RandomSceneOptions(seed);
    ASSERT_NO_THROW(o.Check());
    ASSERT_GE(o.marker_size_mm, 12.0);
    ASSERT_LE(o.marker_size_mm, 30.0);
    ASSERT_GE(o.exposure_s, 0.001);
    ASSERT_LE(o.exposure_s, std::min(0.016, 1.0 / o.fps) + 1e-12);
    ASSERT_GE(o.noise, 1.0);
    ASSERT_LE(o.noise, 8.0);
    ASSERT_GE(o.gain, 0.5);
    ASSERT_LE(o.gain, 1.6);
    ASSERT_GE(o.crf, 18);
    ASSERT_LE(o.crf, 32);
    ASSERT_GE(o.width, 640);
    ASSERT_LE(o.width, 3840);
    ASSERT_GE(o.subject_height_m, 1.2);
    ASSERT_LE(o.subject_height_m, 1.95);
    ASSERT_GE(o.speed_mps, 0.8);
    ASSERT_LE(o.speed_mps, 2.0);
    ASSERT_GE(o.lead_in_s, 0.0);
    ASSERT_LE(o.lead_in_s, 30.0);
    ASSERT_LE(o.duration_s, 60.0);
    ASSERT_GE(o.framing.distance_m, R::kDistanceMinM);
    ASSERT_LE(o.framing.distance_m, R::kDistanceMaxM);
    fps.insert(o.fps);
    heights.insert(o.height);
    looks.insert(o.marker);
    mk_lo = std::min(mk_lo, o.marker_size_mm), mk_hi = std::max(mk_hi, o.marker_size_mm);
    ex_lo = std::min(ex_lo, o.exposure_s), ex_hi = std::max(ex_hi, o.exposure_s);
    h_lo = std::min(h_lo, o.subject_height_m), h_hi = std::max(h_hi, o.subject_height_m);
    v_lo = std::min(v_lo, o.speed_mps), v_hi = std::max(v_hi, o.speed_mps);
    li_hi = std::max(li_hi, o.lead_in_s);
    passers += o.passer;
    light_shirts += o.shirt_rgb[0] >= 200 && o.shirt_rgb[1] >= 200;
    with_distractors += !o.distractors.empty();
    ASSERT_EQ(o.scene["random_scene_seed"].get<std::uint64_t>(), seed);
  }
  EXPECT_EQ(fps, (std::set<int>{25, 30, 50, 60, 120}));
  EXPECT_EQ(heights, (std::set<int>{480, 540, 720, 1080, 1440, 2160}));
  EXPECT_EQ(looks, (std::set<std::string>{"matte", "retro", "color"}));
  // 300 uniform draws reach within ~2 % of each range's ends.
  EXPECT_LT(mk_lo, 12.6);
  EXPECT_GT(mk_hi, 29.4);
  EXPECT_LT(ex_lo, 0.0015);
  EXPECT_GT(ex_hi, 0.0155);
  EXPECT_LT(h_lo, 1.23);
  EXPECT_GT(h_hi, 1.92);
  EXPECT_LT(v_lo, 0.85);
  EXPECT_GT(v_hi, 1.95);
  EXPECT_GT(li_hi, 29.0);
  EXPECT_GT(passers, 100);
  EXPECT_GT(light_shirts, 30);
  EXPECT_GT(with_distractors, 150);
}

TEST(RandomScene, SameSeedSameSceneAndCapsAreHonoured) {
  EXPECT_EQ(RandomSceneOptions(42).scene.dump(), RandomSceneOptions(42).scene.dump());
  EXPECT_NE(RandomSceneOptions(42).scene.dump(), RandomSceneOptions(43).scene.dump());
  RandomSceneLimits lim;
  lim.max_lead_in_s = 0.5;
  lim.max_duration_s = 2.5;
  lim.max_height_px = 720;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const SynthOptions a = RandomSceneOptions(seed), b = RandomSceneOptions(seed, lim);
    EXPECT_LE(b.lead_in_s, 0.5);
    EXPECT_LE(b.duration_s, 2.5);
    EXPECT_LE(b.height, 720);
    // The other conditions are the same draw.
    EXPECT_EQ(a.marker_size_mm, b.marker_size_mm);
    EXPECT_EQ(a.fps, b.fps);
    EXPECT_EQ(a.marker, b.marker);
    EXPECT_EQ(a.speed_mps, b.speed_mps);
  }
  // --max-walk: the clip ends at most that long after the (capped) lead-in, and is not cut
  // shorter than that by it.
  RandomSceneLimits walk;
  walk.max_lead_in_s = 5.0;
  walk.max_walk_s = 3.0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const SynthOptions a = RandomSceneOptions(seed), b = RandomSceneOptions(seed, walk);
    EXPECT_LE(b.duration_s, b.lead_in_s + 3.0 + 1e-12);
    if (a.duration_s < 60.0) {  // the walk after the lead-in is the drawn one, up to the cap
      EXPECT_NEAR(b.duration_s, std::min(a.duration_s - a.lead_in_s + b.lead_in_s, b.lead_in_s + 3.0), 1e-9)
          << "seed " << seed;
    }
  }
  walk.max_walk_s = 0.2;
  EXPECT_THROW(walk.Check(), InputError);
}

TEST(RandomScene, TheScaledWalkHasTheDrawnHeightAndSpeed) {
  for (std::uint64_t seed : {3, 17, 29}) {
    SynthOptions o = RandomSceneOptions(seed);
    const SynthScene scene(o);
    EXPECT_NEAR(scene.model().speed_mps(), o.speed_mps, 1e-9);
    // Trochanter progression over one stride = speed x period.
    const Walk& w = scene.walk();
    const double T = scene.model().period_s();
    const double t0 = w.centre_time_s();
    const double dx = std::abs(w.Landmark(Landmark::kTrochanter, t0 + T).x - w.Landmark(Landmark::kTrochanter, t0).x);
    EXPECT_NEAR(dx, o.speed_mps * T, 1e-6);
    // Lengths scale with height: thigh = 0.314 m x H / 1.56 m.
    EXPECT_NEAR(w.skeleton().thigh_m, 0.3142 * o.subject_height_m / 1.56, 0.002);
    // The trochanter is at the image centre's lab x at centre_time_s.
    EXPECT_NEAR(w.BoneLandmark(Landmark::kTrochanter, t0).x, 2.5, 1e-9);
  }
}

// Motion blur: render a frame of a scene with a long exposure and no noise twice, with the
// markers in two greys; the difference is the markers' coverage alone. The metatarsal's streak
// in swing is long, and its coverage centroid is at the frame-time (mid-exposure) truth.
TEST(RandomScene, StreakCentroidIsTheMidExposurePosition) {
  SynthOptions o = RandomSceneOptions(5);
  o.width = 1280;
  o.height = 720;
  o.fps = 25;
  o.exposure_s = 0.016;
  o.noise = 0.0;
  o.marker = "color";
  o.marker_rgb = {245, 245, 245};
  o.passer = false;
  SynthOptions o2 = o;
  o2.marker_rgb = {100, 100, 100};
  const SynthScene scene(o), scene2(o2);
  const int i = LandmarkIndex(Landmark::kMetatarsal);
  int best = -1;
  double best_streak = 0;
  for (int f = 0; f < scene.frames(); f += 1) {
    const BodyPose p = scene.walk().PoseAt(scene.FrameTime(f));
    const cv::Point2d px = scene.camera().Project(p.landmark[i]);
    if (px.x < 60 || px.x > o.width - 60 || px.y < 60 || px.y > o.height - 60) continue;
    const cv::Point2d a = scene.camera().Project(scene.walk().Landmark(Landmark::kMetatarsal, scene.FrameTime(f) - 0.008));
    const cv::Point2d b = scene.camera().Project(scene.walk().Landmark(Landmark::kMetatarsal, scene.FrameTime(f) + 0.008));
    if (cv::norm(b - a) > best_streak) best_streak = cv::norm(b - a), best = f;
  }
  ASSERT_GE(best, 0);
  cv::Mat img, img2;
  const FrameTruth t = scene.RenderFrame(best, img);
  scene2.RenderFrame(best, img2);
  ASSERT_TRUE(t.visible[i]);
  EXPECT_NEAR(t.streak_px[i], best_streak, 1e-6);
  ASSERT_GT(t.streak_px[i], 10.0);  // a real streak
  const cv::Point2d c = t.px[i];
  const double reach = 0.5 * t.streak_px[i] + 2.0 * t.radius_px[i] + 2.0;
  double sw = 0, sx = 0, sy = 0;
  for (int y = std::max(0, int(c.y - reach)); y <= std::min(o.height - 1, int(c.y + reach)); ++y) {
    for (int x = std::max(0, int(c.x - reach)); x <= std::min(o.width - 1, int(c.x + reach)); ++x) {
      if (std::hypot(x - c.x, y - c.y) > reach) continue;
      const double v = double(img.at<cv::Vec3b>(y, x)[1]) - double(img2.at<cv::Vec3b>(y, x)[1]);
      sw += v, sx += v * x, sy += v * y;
    }
  }
  ASSERT_GT(sw, 0);
  std::cout << "streak " << t.streak_px[i] << " px (radius " << t.radius_px[i] << "); centroid - truth: "
            << sx / sw - c.x << ", " << sy / sw - c.y << " px\n";
  // The swing foot's path curves little over 16 ms: the centroid is within 0.2 px of the
  // mid-exposure position (8-bit rounding of the two renders adds < 0.05 px).
  EXPECT_NEAR(sx / sw, c.x, 0.2);
  EXPECT_NEAR(sy / sw, c.y, 0.2);
}

}  // namespace
}  // namespace sagitta::synth
