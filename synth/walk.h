// The synthetic walk: Winter's periodic stride placed in the lab, in either direction, with the
// far leg half a stride out of phase and a swinging arm; everything a frame renderer needs.
//
// Time t (s) is clip time (0 at the first frame). Model time tau = t + phase_s (see GaitModel).
// Lab frame (docs/conventions.md): x to the image's right, y up, walking plane z = 0.
// Walking frame: x_walk = x_lab (left_to_right) or x_walk = -x_lab (right_to_left).
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "core/landmarks.h"
#include "synth/gait_model.h"

namespace sagitta::synth {

struct WalkOptions {
  bool right_to_left = false;     // walking direction in the image
  double centre_x_m = 2.5;        // lab x of the trochanter at mid-clip
  double duration_s = 4.0;        // clip length (used to centre the walk and the plate stance)
  double phase_jitter_s = 0.0;    // extra model-time offset (seed-dependent variety), |.| < T/2
  // The shoulder landmark sits on the trochanter -> rib-cage line at this distance from the
  // trochanter (Winter has a rib-cage marker only). 0.48 m: for this 1.56 m subject shoulder
  // height ~0.818 H = 1.28 m (Drillis & Contini) minus trochanter height ~0.79 m.
  double shoulder_from_trochanter_m = 0.48;
  double far_side_z_m = -0.18;    // far leg / far arm plane (behind the walking plane)
  double near_arm_z_m = 0.08;     // near arm plane (lateral of the trunk, toward the camera)
  double arm_swing_deg = 18.0;    // upper-arm swing amplitude about its mean
  void Check() const;
};

// A body pose in the lab frame (m). Near-side markers are in z = 0.
struct BodyPose {
  std::array<cv::Point3d, kNumLandmarks> landmark;  // shoulder .. metatarsal (near side)
  cv::Point3d rib, toe;                             // near side extras (trunk, foot outline)
  // Far leg: trochanter, condyle, malleolus, heel, metatarsal, toe (z = far_side_z_m).
  std::array<cv::Point3d, 6> far_leg;
  // Arms: shoulder joint, elbow, wrist, fingertip.
  std::array<cv::Point3d, 4> near_arm, far_arm;
  cv::Point3d head;  // head centre
};

class Walk {
 public:
  Walk(const GaitModel& model, const WalkOptions& options);

  const WalkOptions& options() const { return options_; }
  const GaitModel& model() const { return model_; }
  // Model time at clip time t.
  double Tau(double t) const { return t + phase_s_; }
  BodyPose PoseAt(double t) const;
  // Near-side landmark in the lab frame at clip time t (z = 0).
  cv::Point3d Landmark(sagitta::Landmark l, double t) const;

  // Lab x of a walking-frame (Winter) x coordinate.
  double LabX(double x_walk_model) const;
  // Sign of lab x per walking-frame x: +1 left_to_right, -1 right_to_left.
  double Mirror() const { return options_.right_to_left ? -1.0 : 1.0; }

  // The near-foot stance put on the force plate: heel contact and toe-off in clip time, and the
  // stride index k (model time of that heel contact = heel_contact_s + k T).
  double plate_heel_contact_s() const { return plate_hc_s_; }
  double plate_toe_off_s() const { return plate_hc_s_ + stance_s_; }
  int plate_stride() const { return plate_stride_; }

 private:
  Eigen::Vector2d W(WinterMarker m, double tau) const { return model_.Position(m, tau); }
  cv::Point3d Lab(const Eigen::Vector2d& p, double z) const { return {LabX(p.x()), p.y(), z}; }

  const GaitModel& model_;
  WalkOptions options_;
  double phase_s_ = 0.0;    // tau - t
  double x_ref_ = 0.0;      // walking-frame x mapped to centre_x_m
  double plate_hc_s_ = 0.0, stance_s_ = 0.0;
  int plate_stride_ = 0;
  double hip_phase_rad_ = 0.0;  // phase of the near hip flexion's first harmonic
  double arm_mean_deg_ = 0.0;   // mean upper-arm angle from the trunk axis, forward positive
};

}  // namespace sagitta::synth
