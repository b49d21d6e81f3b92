// Inverse dynamics of a planar open chain, Newton–Euler "foot up" (the method paper's Eqs. 8–11,
// Winter's free-body procedure): from the foot, with the ground load, the force and moment at each
// segment's proximal joint follow from its measured CM acceleration and angular acceleration and
// the (reversed) load at its distal joint.
#pragma once

#include "dynamics/chain.h"

namespace sagitta::dynamics {

// Per frame, segment k (foot = 0) satisfies
//   m a = R_p − R_d + m g,                         (R_d = the load on segment k−1 at its proximal
//   I α = M_p − M_d + (p − c) × R_p − (d − c) × R_d   joint; for the foot R_d, M_d = −ground load)
// and is solved for R_p, M_p (Winter's convention, ON the segment AT its proximal joint). For the
// foot the ground force F acts at the COP with moment (cop − c) × F + free moment = M_0 − c × F.
// The hat, if present, has no proximal joint: its unbalanced load is returned as hat_residual.
ChainLoads NewtonEulerFootUp(const ChainInput& in);

}  // namespace sagitta::dynamics
