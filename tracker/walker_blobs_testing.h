// Synthetic blob lists of a stick walker for the tracker's unit tests (acquisition_test.cpp,
// both_ways_test.cpp): known answers without a video.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/acquisition.h"

namespace sagitta::testing_walker {

inline Blob At(cv::Point2d c, double contrast = 200) {
  Blob b;
  b.center = c;
  b.area_px = 32;
  b.radius_px = std::sqrt(32 / std::numbers::pi);
  b.edge_radius_px = b.radius_px;
  b.contrast = contrast;
  b.peak = contrast + 30;
  b.background = 30;
  b.circularity = 0.9;
  b.score = 0.9;
  b.fill = 1.0;
  b.length_px = b.width_px = 2 * b.radius_px;
  return b;
}

// An upright walker (left to right) with the hip at `hip`: trunk, thigh and shank of 125, 90 and
// 105 px, the thigh flexed `thigh_deg` and the shank `leg_deg` from the vertical (positive =
// distal end ahead), heel 22 px behind and metatarsal 35 px ahead of the malleolus, 20 px below,
// the foot turned toe-up by `foot_deg` about the malleolus (knee flexion = thigh - leg, ankle
// dorsiflexion = foot - leg).
inline std::vector<Blob> Walker(cv::Point2d hip, double thigh_deg = 10, double leg_deg = -5,
                                double trunk_dx = 5, double thigh_px = 90, double foot_deg = 0) {
  const double r = std::numbers::pi / 180;
  const cv::Point2d s = hip + cv::Point2d(trunk_dx, -125);
  const cv::Point2d c = hip + thigh_px * cv::Point2d(std::sin(thigh_deg * r), std::cos(thigh_deg * r));
  const cv::Point2d m = c + 105 * cv::Point2d(std::sin(leg_deg * r), std::cos(leg_deg * r));
  const double cf = std::cos(foot_deg * r), sf = std::sin(foot_deg * r);
  auto foot = [&](double dx, double dy) { return m + cv::Point2d(dx * cf + dy * sf, dy * cf - dx * sf); };
  return {At(s), At(hip), At(c), At(m), At(foot(-22, 20)), At(foot(35, 20))};
}

// Frames of a walker in view from frame `walker_from` on, crossing left to right at 2 px per
// frame (25 Hz), with static background blobs and, in three frames from `chance_from`, a chance
// set of six blobs that fits the body model better (more contrast) than the walker (a passer's
// highlights, texture): consistent from frame to frame, so only its confirmation rejects it.
struct Clip {
  std::vector<FrameDetections> frames;
};

inline Clip MakeClip(int n, long long walker_from, long long chance_from) {
  Clip c;
  for (int k = 0; k < n; ++k) {
    FrameDetections f;
    f.frame = k;
    f.time_s = k / 25.0;
    if (k >= walker_from) {
      // A gait-like swing of the thigh and shank (the lengths stay the same).
      const double phase = 2 * std::numbers::pi * k / 28.0;
      f.blobs = Walker({200 + 2.0 * k, 300}, 10 + 15 * std::sin(phase), -5 + 20 * std::sin(phase - 1));
    }
    f.blobs.push_back(At({50, 50}, 150));
    f.blobs.push_back(At({600, 420}, 150));
    if (k >= chance_from && k < chance_from + 3) {
      const std::vector<Blob> chance = Walker({520 + 0.5 * (k - chance_from), 260}, 30, -20);
      for (Blob b : chance) {
        b.contrast = 250;
        f.blobs.push_back(b);
      }
    }
    c.frames.push_back(std::move(f));
  }
  return c;
}

}  // namespace sagitta::testing_walker
