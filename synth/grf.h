// The force-plate record of one near-foot stance: Winter's Table A.5 ground reaction on the right
// foot (foot_ground_Rx_N, foot_ground_Ry_N, foot_ground_copx_m) re-timed to the synthetic stance
// and resampled.
//
// Winter's GRF is non-zero on frames 28..69 (HCR at 28, TOR at 70); the samples of frames 27..70
// (zeros at both ends) are interpolated linearly at model time tau_w = tau - k T, where k is the
// stride of the plate stance, so the synthetic stance is Winter's, shifted in time. Winter's COP
// (his lab x) is carried by the same shift as the markers (k v T) and mapped to the lab like
// them; in right_to_left walks fx and cop_x are mirrored (docs/conventions.md). Outside the
// stance fx = fy = 0 and cop_x holds the stance's first / last value.
//
// By default the forces are made consistent with the motion (docs/synth.md "Plate force"): the
// synthetic motion is Winter's markers projected onto the first `harmonics` Fourier harmonics of
// the stride (GaitModel), so no segment of it decelerates at heel strike faster than that band
// allows. Winter's force, sampled at 70 Hz, starts with a heel-strike transient (Rx +37 N at HCR,
// -44 N two frames later) that on his subject was balanced by the foot and shank stopping. On the
// band-limited motion nothing balances it, and the joint loads computed from the bones (the
// truth, dynamics/truth_loads.h) carried it to the hip as a moment no body would feel. So the
// stance samples are projected onto the same harmonics as the motion before they are
// interpolated: one stride of Winter's force (frames 1..69, zero outside 28..69), its
// least-squares Fourier series truncated at the motion's harmonics, evaluated at frames 28..69.
#pragma once

#include "core/time_series.h"
#include "synth/walk.h"

namespace sagitta::synth {

struct ForcesOptions {
  double rate_hz = 1000.0;  // sampling rate
  double duration_s = 4.0;  // record from 0 to duration (inclusive of 0, exclusive of duration)
  double force_scale = 1.0; // multiplies fx, fy (another subject's body weight / Winter's)
  // true: the stance samples projected onto the motion's harmonics (above); false: Winter's
  // samples as measured, heel-strike transient included.
  bool match_motion_band = true;
  void Check() const;
};

// Winter's stance samples (frames 27..70): model time (s), Rx, Ry (N), COP x (Winter's lab, m).
struct WinterGrf {
  std::vector<double> tau_s, fx_n, fy_n, cop_x_m;
};
WinterGrf LoadWinterGrf(double winter_dt_s);

// `g` with fx, fy at the loaded samples (frames 28..69) replaced by one stride's Fourier series
// truncated at `harmonics` (>= 1; the stride = Winter's frames 1..69, 69 samples, zero where
// unloaded); fy is held >= 0 (a plate does not pull). The end samples (frames 27, 70) stay zero
// and cop_x is unchanged.
WinterGrf ProjectOntoStrideHarmonics(const WinterGrf& g, int harmonics);

// time_s, fx_N, fy_N, cop_x_m in the lab frame.
TimeSeries MakePlateForces(const Walk& walk, const ForcesOptions& options);

}  // namespace sagitta::synth
