// Forward-dynamics check: integrating the chain driven by the inverse-dynamics moments must
// reproduce the motion the moments were computed from.
#include "dynamics/forward.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "dynamics/newton_euler.h"

namespace sagitta::dynamics {
namespace {


// A rigid three-segment leg swinging with analytic motion, both guiding modes, both drives: with
// the rigid inverse dynamics at every stage the only error is RK4's; with the given Newton–Euler
// moments (consistent here, the chain being rigid) also their spline interpolation between frames.
TEST(Forward, RigidChainReproducesItsOwnMotion) {
  ChainInput in;
  const double L_th = 0.314, L_leg = 0.421;
  SegmentTrack th{"thigh", 5.67, 0.0535, {}}, leg{"leg", 2.66, 0.035, {}}, ft{"foot", 0.79, 0.0028, {}};
  auto P = [](const Vec2& s) { return Vec2(-s.y(), s.x()); };
  for (int i = 0; i <= 70; ++i) {
    const double t = i / 100.0;
    // Hip translating; segment angles sinusoidal (rad), derivatives analytic.
    const Vec2 H(1.2 * t, 0.9 + 0.01 * std::sin(10 * t));
    const Vec2 Hv(1.2, 0.1 * std::cos(10 * t)), Ha(0, -1.0 * std::sin(10 * t));
    const double w = 6.0;
    const double p[3] = {M_PI / 2 + 0.3 * std::sin(w * t), M_PI / 2 - 0.5 * std::sin(w * t - 0.6),
                         0.2 * std::sin(w * t + 0.4)};
    const double pd[3] = {0.3 * w * std::cos(w * t), -0.5 * w * std::cos(w * t - 0.6),
                          0.2 * w * std::cos(w * t + 0.4)};
    const double pdd[3] = {-0.3 * w * w * std::sin(w * t), 0.5 * w * w * std::sin(w * t - 0.6),
                           -0.2 * w * w * std::sin(w * t + 0.4)};
    auto pt = [&](const Vec2& x, const Vec2& v, const Vec2& a, int k, const Vec2& r,
                  Vec2* ox, Vec2* ov, Vec2* oa) {
      const Vec2 s = Eigen::Rotation2Dd(p[k]) * r;
      *ox = x + s;
      *ov = v + pd[k] * P(s);
      *oa = a + pdd[k] * P(s) - pd[k] * pd[k] * s;
    };
    Vec2 cth, vth, ath, K, Kv, Ka, cl, vl, al, A, Av, Aa, cf, vf, af, M, Mv, Ma;
    pt(H, Hv, Ha, 0, Vec2(-0.136, 0), &cth, &vth, &ath);
    pt(H, Hv, Ha, 0, Vec2(-L_th, 0), &K, &Kv, &Ka);
    pt(K, Kv, Ka, 1, Vec2(-0.182, 0), &cl, &vl, &al);
    pt(K, Kv, Ka, 1, Vec2(-L_leg, 0), &A, &Av, &Aa);
    pt(A, Av, Aa, 2, Vec2(0.04, -0.03), &cf, &vf, &af);
    pt(A, Av, Aa, 2, Vec2(0.12, -0.06), &M, &Mv, &Ma);
    in.time_s.push_back(t);
    th.frames.push_back({cth, vth, ath, p[0], pd[0], pdd[0], H, K});
    leg.frames.push_back({cl, vl, al, p[1], pd[1], pdd[1], K, A});
    ft.frames.push_back({cf, vf, af, p[2], pd[2], pdd[2], A, M});
    in.foot_load.push_back(GroundLoad{});
  }
  in.segments = {ft, leg, th};
  const ChainLoads ne = NewtonEulerFootUp(in);
  for (GuidedSegment g : {GuidedSegment::kRoot, GuidedSegment::kFoot}) {
    for (ForwardDrive d : {ForwardDrive::kRigidInverseDynamics, ForwardDrive::kGivenLoads}) {
      ForwardOptions o;
      o.guided = g;
      o.drive = d;
      const ForwardResult fr = SimulateForward(in, ne, 0, in.time_s.size() - 1, o);
      for (double e : fr.max_abs_error_deg) EXPECT_LT(e, 0.05);
      EXPECT_LT(fr.max_constraint_violation_m, 1e-6);
      // The rigid chain's inverse dynamics at the frames are the given Newton–Euler moments (the
      // reference passes through the analytic values and derivatives at every frame).
      if (d == ForwardDrive::kRigidInverseDynamics) {
        for (double e : fr.drive_moment_rms_Nm) EXPECT_LT(e, 1e-9);
      }
    }
  }
}

// An inverted pendulum: the foot held still, the leg upright above the ankle with zero ankle
// moment and the ground force under the ankle carrying both weights — an unstable equilibrium
// whose growth rate is sqrt(m g d / (I + m d²)) (d: ankle to leg CM). The linearisation must find
// it, and the perturbed simulations must reach 1° when the linear solutions do: an initial error
// δ0 grows as δ0 cosh(λt); a constant moment error ΔM gives ΔM / (I_ankle λ²) (cosh(λt) − 1).
TEST(Forward, InvertedPendulumGrowthRateAndHorizons) {
  const double mf = 1.0, ml = 3.0, il = 0.03, d = 0.2;
  ChainInput in;
  SegmentTrack ft{"foot", mf, 0.003, {}}, leg{"leg", ml, il, {}};
  for (int i = 0; i <= 150; ++i) {
    in.time_s.push_back(i / 100.0);
    ft.frames.push_back({Vec2(0.0, 0.05), Vec2::Zero(), Vec2::Zero(), 0.0, 0.0, 0.0,
                         Vec2(0.0, 0.1), Vec2(0.1, 0.05)});
    leg.frames.push_back({Vec2(0.0, 0.1 + d), Vec2::Zero(), Vec2::Zero(), M_PI / 2, 0.0, 0.0,
                          Vec2(0.0, 0.5), Vec2(0.0, 0.1)});
    GroundLoad g;
    g.force = Vec2(0.0, (mf + ml) * kGravity);
    g.contact = true;
    in.foot_load.push_back(g);
  }
  in.segments = {ft, leg};
  const ChainLoads ne = NewtonEulerFootUp(in);
  ASSERT_NEAR(ne.joints[0][0].moment, 0.0, 1e-12);
  ASSERT_NEAR(ne.joints[1][0].force.norm(), 0.0, 1e-12);
  const ForwardStability st = AnalyseForwardStability(in, ne, 0, 150);
  const double ip = il + ml * d * d, lambda = std::sqrt(ml * kGravity * d / ip);
  EXPECT_NEAR(st.max_growth_rate_per_s, lambda, 1e-5 * lambda);
  EXPECT_NEAR(st.mean_growth_rate_per_s, lambda, 1e-5 * lambda);
  EXPECT_NEAR(std::log(st.frozen_amplification), lambda * 1.5, 1e-4);
  // Horizons are sampled at the frames (0.01 s).
  EXPECT_NEAR(st.initial_angle_horizon_s, std::acosh(1.0 / 0.01) / lambda, 0.011);
  const double one_deg = M_PI / 180;
  EXPECT_NEAR(st.moment_horizon_s, std::acosh(1 + one_deg * ip * lambda * lambda / 0.1) / lambda, 0.011);
}

}  // namespace
}  // namespace sagitta::dynamics
