#include "synth/walk.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace sagitta::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Arm segment lengths for a 1.56 m subject (Drillis & Contini: upper arm 0.186 H, forearm
// 0.146 H, hand 0.108 H).
constexpr double kUpperArmM = 0.29, kForearmM = 0.23, kHandM = 0.17;
// Mean upper-arm angle and elbow flexion relative to the trunk's downward axis (forward
// positive). Chosen so the forearm sweeps across the trochanter twice per stride.
constexpr double kArmMeanDeg = -3.0, kElbowDeg = 14.0;

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

double Angle(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d d = to - from;
  return std::atan2(d.y(), d.x());
}

}  // namespace

void WalkOptions::Check() const {
  SAGITTA_CHECK_OPTION(duration_s > 0.0, "duration", duration_s, "> 0 s");
  SAGITTA_CHECK_OPTION(shoulder_from_trochanter_m > 0.2 && shoulder_from_trochanter_m < 0.8,
                       "shoulder_from_trochanter_m", shoulder_from_trochanter_m, "in (0.2, 0.8) m");
  SAGITTA_CHECK_OPTION(std::abs(phase_jitter_s) < 0.5, "phase_jitter_s", phase_jitter_s, "|.| < 0.5 s");
  SAGITTA_CHECK_OPTION(far_side_z_m < 0.0, "far_side_z_m", far_side_z_m, "< 0 (behind the walking plane)");
  SAGITTA_CHECK_OPTION(near_arm_z_m > 0.0, "near_arm_z_m", near_arm_z_m, "> 0 (in front)");
}

Walk::Walk(const GaitModel& model, const WalkOptions& options) : model_(model), options_(options) {
  options_.Check();
  const double T = model_.period_s();
  stance_s_ = 42.0 * model_.winter_dt_s();  // HCR frame 28 -> TOR frame 70
  // Put a near-foot stance in the middle of the clip (the force plate), then jitter.
  const double hc_target = 0.5 * options_.duration_s - 0.5 * stance_s_;
  double phase = std::fmod(model_.heel_contact_s() - hc_target, T);
  if (phase < 0) phase += T;
  phase_s_ = phase + options_.phase_jitter_s;
  // Heel contacts at t = heel_contact_s + k T - phase_s_; take the one nearest the target.
  plate_stride_ = static_cast<int>(std::lround((hc_target + phase_s_ - model_.heel_contact_s()) / T));
  plate_hc_s_ = model_.heel_contact_s() + plate_stride_ * T - phase_s_;
  x_ref_ = W(WinterMarker::kHip, Tau(0.5 * options_.duration_s)).x();

  // Arm swing: a sinusoid locked to the first harmonic of the near hip flexion, in anti-phase
  // (the near arm swings back while the near thigh swings forward).
  const double w = 2.0 * std::numbers::pi / T;
  double a1 = 0.0, b1 = 0.0;
  constexpr int kSteps = 200;
  for (int i = 0; i < kSteps; ++i) {
    const double tau = T * i / kSteps;
    const double hip = Angle(W(WinterMarker::kKnee, tau), W(WinterMarker::kHip, tau)) -
                       Angle(W(WinterMarker::kHip, tau), W(WinterMarker::kRibcage, tau));
    a1 += hip * std::cos(w * tau);
    b1 += hip * std::sin(w * tau);
  }
  hip_phase_rad_ = std::atan2(b1, a1);
  // Mean arm angle: chosen so that the forearm sweeps symmetrically across the trochanter (it
  // crosses it at mid-swing, where it is fastest: short occlusions, twice per stride).
  arm_mean_deg_ = kArmMeanDeg;
  for (int iter = 0; iter < 4; ++iter) {
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 60; ++i) {
      const BodyPose p = PoseAt(T * i / 60.0 - phase_s_);
      const cv::Point3d tr = p.landmark[LandmarkIndex(sagitta::Landmark::kTrochanter)];
      for (int k = 0; k < 3; ++k) {
        const cv::Point3d a = p.near_arm[k], b = p.near_arm[k + 1];
        if ((a.y - tr.y) * (b.y - tr.y) > 0 || a.y == b.y) continue;
        const double off = Mirror() * (a.x + (tr.y - a.y) / (b.y - a.y) * (b.x - a.x) - tr.x);
        lo = std::min(lo, off);
        hi = std::max(hi, off);
      }
    }
    if (hi < lo) break;
    arm_mean_deg_ -= std::atan(0.5 * (lo + hi) / options_.shoulder_from_trochanter_m) / kDeg;
  }
}

double Walk::LabX(double x_walk_model) const {
  return options_.centre_x_m + Mirror() * (x_walk_model - x_ref_);
}

cv::Point3d Walk::Landmark(sagitta::Landmark l, double t) const {
  const double tau = Tau(t);
  switch (l) {
    case sagitta::Landmark::kShoulder: {
      const Eigen::Vector2d hip = W(WinterMarker::kHip, tau);
      const Eigen::Vector2d rib = W(WinterMarker::kRibcage, tau);
      return Lab(hip + options_.shoulder_from_trochanter_m * (rib - hip).normalized(), 0.0);
    }
    case sagitta::Landmark::kTrochanter: return Lab(W(WinterMarker::kHip, tau), 0.0);
    case sagitta::Landmark::kCondyle: return Lab(W(WinterMarker::kKnee, tau), 0.0);
    case sagitta::Landmark::kMalleolus: return Lab(W(WinterMarker::kAnkle, tau), 0.0);
    case sagitta::Landmark::kHeel: return Lab(W(WinterMarker::kHeel, tau), 0.0);
    case sagitta::Landmark::kMetatarsal: return Lab(W(WinterMarker::kMet5, tau), 0.0);
  }
  SAGITTA_CHECK(false, "unknown landmark");
  return {};
}

BodyPose Walk::PoseAt(double t) const {
  const double tau = Tau(t);
  const double T = model_.period_s();
  BodyPose pose;
  for (const auto l : kAllLandmarks) pose.landmark[LandmarkIndex(l)] = Landmark(l, t);
  pose.rib = Lab(W(WinterMarker::kRibcage, tau), 0.0);
  pose.toe = Lab(W(WinterMarker::kToe, tau), 0.0);

  // Far leg: the near leg half a stride ago, carried forward by half a stride length.
  const Eigen::Vector2d half_stride(model_.speed_mps() * 0.5 * T, 0.0);
  const std::array<WinterMarker, 6> leg = {WinterMarker::kHip, WinterMarker::kKnee, WinterMarker::kAnkle,
                                           WinterMarker::kHeel, WinterMarker::kMet5, WinterMarker::kToe};
  for (int i = 0; i < 6; ++i) pose.far_leg[i] = Lab(W(leg[i], tau - 0.5 * T) + half_stride, options_.far_side_z_m);

  // Arms in the walking frame: angles from the trunk's downward axis, forward positive.
  const Eigen::Vector2d hip = W(WinterMarker::kHip, tau);
  const Eigen::Vector2d rib = W(WinterMarker::kRibcage, tau);
  const Eigen::Vector2d down = (hip - rib).normalized();
  const Eigen::Vector2d shoulder = hip - options_.shoulder_from_trochanter_m * down;
  const double n = std::cos(2.0 * std::numbers::pi * tau / T - hip_phase_rad_);
  auto arm = [&](double swing, double z, std::array<cv::Point3d, 4>& out) {
    // Forward is +x in the walking frame, i.e. counter-clockwise from "down".
    const double upper = (arm_mean_deg_ + swing) * kDeg;
    const double fore = upper + (kElbowDeg + 0.4 * std::max(0.0, swing)) * kDeg;
    const Eigen::Vector2d elbow = shoulder + kUpperArmM * Rotate(down, upper);
    const Eigen::Vector2d wrist = elbow + kForearmM * Rotate(down, fore);
    const Eigen::Vector2d tip = wrist + kHandM * Rotate(down, fore + 5.0 * kDeg);
    out = {Lab(shoulder, z), Lab(elbow, z), Lab(wrist, z), Lab(tip, z)};
  };
  arm(-options_.arm_swing_deg * n, options_.near_arm_z_m, pose.near_arm);
  arm(options_.arm_swing_deg * n, options_.far_side_z_m - 0.05, pose.far_arm);
  pose.head = Lab(shoulder - 0.25 * down + Eigen::Vector2d(0.03, 0.0), -0.05);
  return pose;
}

}  // namespace sagitta::synth
