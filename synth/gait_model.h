// A periodic, smooth model of one stride of Winter's Appendix A walking trial (Table A.1 raw
// markers, right side, sagittal plane), for synthesising arbitrarily long walks.
//
// Each marker coordinate is fitted by least squares over all 106 raw frames, with the time taken
// modulo the stride period T (toe-off right at frames 1 and 70, T = 69 dt, dt = 1.501/105 s):
//   x_m(tau) = a_m + v tau + sum_k (c_mk cos(k w tau) + s_mk sin(k w tau)),  w = 2 pi / T,
//   y_m(tau) = b_m        + sum_k (...),
// with one forward speed v shared by all markers (so that segments do not drift apart over
// strides). Frames 71..106 (the second stride) enter the fit at tau mod T, which averages the
// trial's small departures from periodicity. The truncation at `harmonics` (default 8, i.e.
// 8.1 Hz) smooths digitising noise but keeps the low-frequency skin-marker motion, so segment
// lengths vary over the stride as in the real data.
//
// Frame: Winter's (walking frame): x in the walking direction, y up, ground y = 0, metres.
// Model time tau = 0 at Winter's frame 1 (right toe-off).
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace sagitta::synth {

// Table A.1 markers (right side).
enum class WinterMarker : int {
  kRibcage = 0,
  kHip = 1,      // greater trochanter
  kKnee = 2,     // lateral femoral epicondyle
  kFibula = 3,   // head of fibula
  kAnkle = 4,    // lateral malleolus
  kHeel = 5,
  kMet5 = 6,     // 5th metatarsal head
  kToe = 7,
};
inline constexpr int kNumWinterMarkers = 8;
inline constexpr std::array<std::string_view, kNumWinterMarkers> kWinterMarkerNames = {
    "ribcage", "hip", "knee", "fibula", "ankle", "heel", "met5", "toe"};

struct GaitModelOptions {
  int harmonics = 8;  // Fourier harmonics per coordinate (>= 1; 8 -> up to 8.1 Hz)
  // Winter's motion scaled in size and time (random scenes: another subject height and walking
  // speed): Position(tau) = size_scale * P_winter(tau / time_scale), so lengths scale by
  // size_scale, durations by time_scale and the speed by size_scale / time_scale. In (0.3, 3].
  double size_scale = 1.0;
  double time_scale = 1.0;
  void Check() const;
};

// Winter's raw Table A.1 (metres), parsed from the embedded CSV.
struct WinterRawTrial {
  std::vector<double> time_s;  // 106 samples, uniform dt = 1.501 / 105 s (the file rounds to ms)
  std::array<std::vector<Eigen::Vector2d>, kNumWinterMarkers> marker;  // walking frame, m
  double dt_s = 0.0;
};
WinterRawTrial LoadWinterRawTrial();

class GaitModel {
 public:
  explicit GaitModel(const GaitModelOptions& options = {});

  // Stride period T (toe-off to toe-off), s.
  double period_s() const { return period_s_; }
  // Mean forward speed v (shared by all markers), m/s.
  double speed_mps() const { return speed_mps_; }
  // Fourier harmonics per coordinate (GaitModelOptions::harmonics): the motion's band.
  int harmonics() const { return harmonics_; }
  // The size and time scales of GaitModelOptions.
  double size_scale() const { return size_scale_; }
  double time_scale() const { return time_scale_; }
  // Winter's sample interval (times time_scale), s.
  double winter_dt_s() const { return dt_s_; }
  // Model time of the right heel contact (Winter frame 28), s; toe-off is at 0 (and T).
  double heel_contact_s() const { return 27.0 * dt_s_; }
  double toe_off_s() const { return 0.0; }

  // Marker position (walking frame, m) at model time tau (any real tau; periodic + progression).
  Eigen::Vector2d Position(WinterMarker m, double tau) const;
  // RMS of (raw - model) over all 106 frames and both coordinates, m.
  double FitRms(WinterMarker m) const { return fit_rms_m_[static_cast<int>(m)]; }

 private:
  int harmonics_ = 0;
  double size_scale_ = 1.0, time_scale_ = 1.0;
  double period_s_ = 0.0, speed_mps_ = 0.0, dt_s_ = 0.0;
  // Per marker and coordinate: [constant, cos1, sin1, cos2, sin2, ...].
  std::array<std::array<Eigen::VectorXd, 2>, kNumWinterMarkers> coef_;
  std::array<double, kNumWinterMarkers> fit_rms_m_{};
};

}  // namespace sagitta::synth
