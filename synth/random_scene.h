// Domain randomisation of the filming conditions (`sagitta synth --random-scene SEED`, issue 10
// item 6): one seed draws a whole scene -- markers, exposure, noise, gain, white balance,
// compression, resolution, frame rate, camera pose, clothing and skin, static and moving
// distractors, subject size and speed, lead-in -- as SynthOptions for SynthesizeDataset.
// The ranges are listed in docs/synth.md ("Random scenes") and written, with the drawn values,
// into the dataset's scene.json.
#pragma once

#include <cstdint>

#include "synth/synth.h"

namespace sagitta::synth {

// Caps a harness may put on a drawn scene (CI: short clips). A capped value is recorded in
// scene.json next to the drawn one.
struct RandomSceneLimits {
  double max_lead_in_s = 30.0;   // lead-in (empty scene before the subject enters) at most this
  double max_duration_s = 60.0;  // the clip is cut at this length (the walk is not changed)
  // The clip is cut at this long after the lead-in (a harness capping the lead-in and the length
  // keeps a walk in every clip: with --max-duration alone a long lead-in leaves none).
  double max_walk_s = 60.0;
  int max_height_px = 2160;      // resolutions taller than this are not drawn
  void Check() const;
};

// The drawn ranges (docs/synth.md).
struct RandomSceneRanges {
  static constexpr double kMarkerMinMm = 12.0, kMarkerMaxMm = 30.0;
  static constexpr double kExposureMinS = 0.001, kExposureMaxS = 0.016;  // capped at 1 / fps
  static constexpr double kNoiseMin = 1.0, kNoiseMax = 8.0;
  static constexpr double kGainMin = 0.5, kGainMax = 1.6;
  static constexpr double kWhiteBalanceMin = 0.8, kWhiteBalanceMax = 1.25;  // R and B gains, G = 1
  static constexpr int kCrfMin = 18, kCrfMax = 32;
  static constexpr double kHeightMinM = 1.2, kHeightMaxM = 1.95;
  static constexpr double kSpeedMinMps = 0.8, kSpeedMaxMps = 2.0;
  static constexpr double kLeadInMaxS = 30.0;
  static constexpr double kFrameFractionMin = 0.45, kFrameFractionMax = 0.85;  // subject / image height
  static constexpr double kDistanceMinM = 2.5, kDistanceMaxM = 9.0;
  static constexpr double kPitchMinDeg = -5.0, kPitchMaxDeg = 3.0, kYawMaxDeg = 6.0, kRollMaxDeg = 2.5;
};

// Same seed and limits -> the same options (and the same dataset).
SynthOptions RandomSceneOptions(std::uint64_t seed, const RandomSceneLimits& limits = {});

}  // namespace sagitta::synth
