// Typed inputs of the dynamics stage: the kinematics of a planar open chain of rigid segments
// (foot -> leg -> thigh -> optional ½HAT) and the ground load on the foot, per frame, in the
// walking frame (x in the walking direction, y up, ground y = 0; docs/conventions.md), SI units.
//
// The chain is ordered distal -> proximal ("foot up"): segment k's proximal joint is segment
// k+1's distal joint (foot.proximal = ankle = leg.distal, leg.proximal = knee = thigh.distal,
// thigh.proximal = hip). For the ½HAT, `distal` is the hip (its joint with the thigh) and
// `proximal` the shoulder. Joint positions are given per segment, so data whose segment lengths
// are not perfectly constant are used as they are, frame by frame.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace sagitta::dynamics {

using Vec2 = Eigen::Vector2d;

// Standard gravity, m/s², acting along −y.
inline constexpr double kGravity = 9.81;

// Planar cross product (z component of a × b).
inline double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// One segment at one frame.
struct SegmentState {
  Vec2 com = Vec2::Zero();       // CM position, m
  Vec2 com_vel = Vec2::Zero();   // CM velocity, m/s
  Vec2 com_acc = Vec2::Zero();   // CM acceleration, m/s²
  double angle = 0.0;            // rad, counter-clockwise from +x
  double omega = 0.0;            // rad/s, counter-clockwise positive
  double alpha = 0.0;            // rad/s²
  Vec2 proximal = Vec2::Zero();  // proximal joint centre, m
  Vec2 distal = Vec2::Zero();    // distal joint centre (or distal end for the foot), m
};

// One segment over all frames, with its inertial parameters.
struct SegmentTrack {
  std::string name;            // foot, leg, thigh, hat
  double mass_kg = 0.0;
  double inertia_kgm2 = 0.0;   // about the CM, sagittal axis
  std::vector<SegmentState> frames;
};

// The external load on the foot at one frame: ground reaction force acting on the foot and its
// moment about the walking-frame origin (includes the free moment), so that the moment about
// any point p is moment_origin − p × force. `contact` is true when |force| is above the contact
// threshold (the centre of pressure, cop, is defined only then).
struct GroundLoad {
  Vec2 force = Vec2::Zero();     // N
  double moment_origin = 0.0;    // N·m about (0, 0), counter-clockwise positive
  bool contact = false;
  Vec2 cop = Vec2::Zero();       // m (valid only when contact); y = 0 on a level plate
};

// The chain's kinematics and loads. `segments` is ordered distal -> proximal: foot first, then
// leg, thigh and optionally hat; a partial chain holds a prefix (e.g. foot and leg only).
struct ChainInput {
  std::vector<double> time_s;
  std::vector<SegmentTrack> segments;
  std::vector<GroundLoad> foot_load;  // one per frame (zero load in swing)
  double gravity = kGravity;          // m/s², along −y
};

// Loads at one joint at one frame, Winter's convention: the force and moment acting ON the
// distal segment AT its proximal joint (e.g. the ankle entry acts on the foot), walking frame,
// counter-clockwise positive.
struct JointLoad {
  Vec2 force = Vec2::Zero();  // N
  double moment = 0.0;        // N·m
};

// Joint loads per joint (index k = proximal joint of segment k: 0 ankle, 1 knee, 2 hip), per
// frame. `hat_residual` (only with a hat segment) is the load the rest of the body (arms, the
// other leg) must apply to the ½HAT for it to follow its measured motion: force, and moment
// about the ½HAT's CM.
struct ChainLoads {
  std::vector<std::vector<JointLoad>> joints;  // [joint][frame]
  std::vector<JointLoad> hat_residual;         // [frame], empty without hat
};

// Checks sizes and finiteness (SAGITTA_CHECK: a caller's bug otherwise) and that masses and
// inertias are >= 0 (InputError naming the segment).
void ValidateChain(const ChainInput& in);

}  // namespace sagitta::dynamics
