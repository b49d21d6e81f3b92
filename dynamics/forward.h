// Forward-dynamics check (the method paper's Fig. 6, direct integration method): the chain's
// constrained equations of motion are integrated, driven by the joint moments from the inverse
// dynamics and the measured ground load, and the simulated joint angles are compared with the
// measured ones.
//
// What is prescribed and what is simulated: ONE segment is GUIDED — its x, y, φ follow the
// measured trajectory through three rheonomic guiding constraints (the paper's DABIOS guides
// every body) — and the others are FREE: their motion results from integrating
//     M q̈ + Φqᵀ λ = g + Q(moments),   Φq q̈ = γ − 2 a Φ̇ − a² Φ   (Baumgarte, a = baumgarte_rate)
// with the revolute constraints of rigid segments whose body-fixed joint vectors are the median
// over the trial of the measured ones. Which segment is guided:
//   kFoot (for stance): the foot, i.e. the body the ground holds; the leg, thigh (and ½HAT) are
//     free, driven by the ankle, knee (and hip) moments, with the load the rest of the body puts
//     on the top of the chain applied from the inverse dynamics (the hip load on the thigh, or the
//     ½HAT residual). Guiding the foot is what makes stance integrable at all: a free foot of
//     I ≈ 0.003 kg·m² under a 600 N ground force is unstable with a growth rate ~100/s
//     (sqrt(F d / I)), so open-loop moments cannot hold it for even 0.1 s.
//   kRoot (for swing): the most proximal segment; the distal ones hang free under the moments.
// A free chain driven by open-loop moments is still unstable (an inverted pendulum in stance), so
// the drift measures how consistent the moments are with the motion and how fast integration
// errors grow; it is not closed-loop tracking.
#pragma once

#include <vector>

#include "dynamics/chain.h"

namespace sagitta::dynamics {

enum class GuidedSegment { kFoot, kRoot };

struct ForwardOptions {
  GuidedSegment guided = GuidedSegment::kFoot;
  int substeps = 10;             // RK4 steps per kinematic frame interval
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
};

// Simulates frames [first, last] of `in`, driven by the inverse-dynamics `loads` (Winter's
// convention, as from NewtonEulerFootUp: the joint moments between segments; with kFoot also the
// top load) and in.foot_load. Moments and loads are interpolated linearly between frames; the
// guided trajectory by cubic splines of the measured CM position and angle.
ForwardResult SimulateForward(const ChainInput& in, const ChainLoads& loads,
                              std::size_t first, std::size_t last,
                              const ForwardOptions& options = {});

}  // namespace sagitta::dynamics
