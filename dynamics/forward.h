// Forward-dynamics check (the method paper's Fig. 6, direct integration method): the chain's
// constrained equations of motion are integrated, driven by joint moments and the measured ground
// load, from the measured initial state, and the simulated joint angles are compared with the
// measured ones.
//
// What is prescribed and what is simulated: ONE segment is GUIDED — its x, y, φ follow the
// measured trajectory through three rheonomic guiding constraints (the paper's DABIOS guides
// every body) — and the others are FREE: their motion results from integrating
//     M q̈ + Φqᵀ λ = g + Q(moments, loads),   Φq q̈ = γ − 2 a Φ̇ − a² Φ   (Baumgarte, a = rate)
// with the revolute constraints of rigid segments whose body-fixed joint vectors are the median
// over the trial of the measured ones. Baumgarte acts on the joint and guide constraints only (the
// constraint manifold); nothing feeds the simulated joint angles back. Which segment is guided:
//   kFoot (for stance): the foot, the body the ground holds; the leg, thigh (and ½HAT) are free,
//     driven by the ankle, knee (and hip) moments, with the load the rest of the body puts on the
//     top of the chain (the hip load on the thigh, or the ½HAT residual) applied as a prescribed
//     world-frame load. A free foot under a 600 N ground force would be unstable at ~100/s.
//   kRoot (for swing): the most proximal segment; the distal ones hang free under the moments
//     and the ground load on the foot.
//
// The REFERENCE motion is the rigid reconstruction of the measured kinematics: the guided
// segment's CM and angle and every free segment's angle interpolated by cubic splines of the
// measured frames (so the relative joint angles at the frames are the measured ones), the free
// CMs placed by the rigid joint vectors. The measured chain is not rigid (marker lengths vary), so
// moments computed on it are not those of any rigid motion; how the driving loads are obtained:
//   kRigidInverseDynamics (default): Newton–Euler foot up (NewtonEulerFootUp) on the reference
//     motion AT EVERY INTEGRATOR STAGE TIME, with the same inertial parameters and the measured
//     ground load (linear between frames). In continuous time these loads reproduce the reference
//     exactly, so the drift is what integration errors become under the chain's instability; the
//     moments differ from the given (pipeline) ones by ForwardResult::drive_moment_rms_Nm.
//   kGivenLoads: the given `loads` (e.g. the pipeline's Newton–Euler output at the frames),
//     interpolated by cubic splines: the drift then also contains the given moments' inconsistency
//     with the rigid reference, amplified by the instability.
#pragma once

#include <vector>

#include "dynamics/chain.h"

namespace sagitta::dynamics {

enum class GuidedSegment { kFoot, kRoot };
enum class ForwardDrive { kRigidInverseDynamics, kGivenLoads };

struct ForwardOptions {
  GuidedSegment guided = GuidedSegment::kFoot;
  ForwardDrive drive = ForwardDrive::kRigidInverseDynamics;
  // RK4 steps per kinematic frame interval. The stance chain amplifies errors ~10⁶-fold over a
  // stance (AnalyseForwardStability), so the truncation error must be ~1e-9 rad: 40 at 70 Hz.
  int substeps = 40;
  double baumgarte_rate = 20.0;  // 1/s; critically damped constraint stabilisation
  void Check() const;
};

struct ForwardResult {
  std::size_t first_frame = 0, last_frame = 0;  // simulated span (inclusive)
  // Simulated minus measured relative joint angle (φ_distal − φ_proximal) per joint per frame of
  // the span, radians: [joint][frame - first_frame].
  std::vector<std::vector<double>> angle_error_rad;
  std::vector<double> max_abs_error_deg;  // per joint
  double max_constraint_violation_m = 0.0;  // revolute constraints, over the span
  // Per joint: RMS over the span's frames of (driving moment − the given loads' moment), N·m
  // (zero with kGivenLoads): how far the moments that drive the simulation are from the ones
  // handed in (for the pipeline: its written Newton–Euler moments).
  std::vector<double> drive_moment_rms_Nm;
};

// Simulates frames [first, last] of `in`. `loads` are the inverse-dynamics loads per frame
// (Winter's convention, as from NewtonEulerFootUp): with kGivenLoads they drive the simulation
// (joint moments; with kFoot also the top load); with kRigidInverseDynamics they are only
// compared with the driving moments. ProcessingError if the state becomes non-finite.
ForwardResult SimulateForward(const ChainInput& in, const ChainLoads& loads,
                              std::size_t first, std::size_t last,
                              const ForwardOptions& options = {});

// How unstable the free chain is along the reference motion of SimulateForward, and what that
// does to errors over the span (first, last): the open-loop horizon the data can support.
struct ForwardStability {
  // Free coordinates: the angles of the non-guided segments and their rates (state dim 2 k). At
  // every frame of the span, A = ∂(θ̇, θ̈)/∂(θ, θ̇) of the free chain under the driving loads
  // held at their reference values (central differences); growth rate = max Re(eig(A)), 1/s.
  std::vector<double> growth_rate_per_s;   // per frame of the span
  double max_growth_rate_per_s = 0.0;
  double mean_growth_rate_per_s = 0.0;     // over the span's frames
  // exp(∫ growth dt) over the span (trapezoid): the frozen-time estimate of error amplification.
  double frozen_amplification = 0.0;
  // Measured on the nonlinear simulation (finite perturbations of the kRigidInverseDynamics run):
  // the largest max-over-span |joint angle change| (deg) caused by an initial error of 0.01° in
  // one free segment angle, over the free segments ...
  double initial_angle_gain_deg_per_0p01deg = 0.0;
  // ... and by a constant 0.1 N·m error added to one joint moment, over the joints.
  double moment_gain_deg_per_0p1Nm = 0.0;
  // The open-loop horizons: time from the span's start until the first of those responses
  // exceeds 1° (the span's duration if none does), s.
  double initial_angle_horizon_s = 0.0;
  double moment_horizon_s = 0.0;
};

ForwardStability AnalyseForwardStability(const ChainInput& in, const ChainLoads& loads,
                                         std::size_t first, std::size_t last,
                                         const ForwardOptions& options = {});

}  // namespace sagitta::dynamics
