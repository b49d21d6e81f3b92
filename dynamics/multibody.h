// The multibody formulation of the method paper's Section 5 for the planar chain: Cartesian
// coordinates per body q_i = (x_i, y_i, φ_i) (CM position, segment angle), revolute-joint
// constraints between neighbouring segments, guiding (driving) constraints — the root segment's
// x, y, φ and every joint's relative angle — mass matrix M, constraint Jacobian Φq and the
// right-hand side γ of the acceleration constraints. Per frame the augmented system
//
//     [ M   Φqᵀ ] [ q̈ ]   [ g ]
//     [ Φq  0   ] [ λ ] = [ γ ]
//
// is solved (Eigen, LU with partial pivoting); joint reaction forces are the λ of the revolute
// constraints and joint moments the λ of the relative-angle guiding constraints (with the signs
// mapped to Winter's convention below). The root is the most proximal segment (hat when present,
// else the chain's last segment); its guiding multipliers give the hat residual (or, without a
// hat, the hip load).
//
// Sign conventions of the equations: M q̈ + Φqᵀ λ = g, i.e. the constraint forces are −Φqᵀ λ.
// Revolute joint j (segment j's proximal point p_j, shared with segment j+1):
//     Φ = c_j + s_j − c_{j+1} − s_{j+1},  s_i = p_j − c_i (global), ∂(A s')/∂φ = ⊥s = (−s_y, s_x);
//     γ = s_j ω_j² − s_{j+1} ω_{j+1}²  →  force on segment j at p_j:  R_j = −λ_j.
// Relative angle of joint j: Φ = φ_j − φ_{j+1} − θ_j(t), γ = θ̈_j  →  moment on segment j: −λ.
// Root guides: Φ = (x, y, φ)_root − measured(t), γ = measured (a_x, a_y, α).
#pragma once

#include <Eigen/Core>

#include "dynamics/chain.h"

namespace sagitta::dynamics {

// The per-frame system, exposed for tests and the forward simulation.
struct MultibodySystem {
  Eigen::MatrixXd mass;      // M, n × n (n = 3 × bodies)
  Eigen::MatrixXd jacobian;  // Φq, m × n; rows: revolute (2 per joint), relative angles (1 per
                             // joint), root guides (3)
  Eigen::VectorXd gamma;     // γ, m
  Eigen::VectorXd force;     // g, n (gravity, ground load on the foot)
};

// Assembles the system at frame i of `in`, with the joint points and CM positions of that frame.
MultibodySystem AssembleMultibody(const ChainInput& in, std::size_t frame);

struct MultibodySolution {
  ChainLoads loads;
  // q̈ the constraints imply, per frame ([frame] → 3 × bodies): equals the measured CM and
  // angular accelerations when the measured motion is that of a rigid chain.
  std::vector<Eigen::VectorXd> accelerations;
};

// Inverse dynamics by the Lagrange multipliers, every frame. With rigid-chain kinematics the
// loads equal NewtonEulerFootUp's (test: 1e-6 relative).
MultibodySolution MultibodyInverseDynamics(const ChainInput& in);

}  // namespace sagitta::dynamics
