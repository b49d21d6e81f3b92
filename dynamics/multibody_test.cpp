// The Lagrange-multiplier formulation against (a) closed-form loads of a driven two-link
// pendulum and (b) Newton–Euler on the same rigid-chain kinematics.
#include "dynamics/multibody.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "dynamics/newton_euler.h"

namespace sagitta::dynamics {
namespace {

Vec2 U(double phi) { return Vec2(std::cos(phi), std::sin(phi)); }
Vec2 Perp(const Vec2& s) { return Vec2(-s.y(), s.x()); }

// Analytic scalar motion a + b sin(w t + p): value, first and second derivative.
struct Sine {
  double a, b, w, p;
  double v(double t) const { return a + b * std::sin(w * t + p); }
  double d(double t) const { return b * w * std::cos(w * t + p); }
  double dd(double t) const { return -b * w * w * std::sin(w * t + p); }
};

// A point X = P + A(φ) r of a rigid segment: position, velocity, acceleration.
struct Kin {
  Vec2 x, v, a;
};
Kin BodyPoint(const Kin& p, double phi, double om, double al, const Vec2& r_local) {
  const Vec2 s = Eigen::Rotation2Dd(phi) * r_local;
  return Kin{p.x + s, p.v + om * Perp(s), p.a + al * Perp(s) - om * om * s};
}

// ---------------------------------------------------------------------------------------------
// (a) Two-link pendulum hanging from a fixed pivot O = 0, absolute angles φ1(t), φ2(t) driven.
TEST(Multibody, TwoLinkPendulumMatchesClosedFormLoads) {
  const double m1 = 3.0, m2 = 2.0, L1 = 0.5, a1 = 0.22, a2 = 0.18, I1 = 0.07, I2 = 0.03, g = 9.81;
  const Sine f1{-M_PI / 2, 0.6, 5.0, 0.3}, f2{-M_PI / 2 + 0.2, 0.9, 7.0, 1.1};
  ChainInput in;
  in.gravity = g;
  SegmentTrack link2{"foot", m2, I2, {}}, link1{"leg", m1, I1, {}};
  std::vector<double> tau1, tau2;
  std::vector<Vec2> r1, r2;
  for (int i = 0; i < 40; ++i) {
    const double t = 0.025 * i;
    in.time_s.push_back(t);
    const double p1 = f1.v(t), w1 = f1.d(t), al1 = f1.dd(t);
    const double p2 = f2.v(t), w2 = f2.d(t), al2 = f2.dd(t);
    // Link 1: proximal O, CM at a1 along its axis, distal (elbow) at L1. Angles along the axis
    // from the pivot outward (the chain convention only needs joint points and CMs).
    const Kin O{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
    const Kin c1 = BodyPoint(O, p1, w1, al1, Vec2(a1, 0));
    const Kin E = BodyPoint(O, p1, w1, al1, Vec2(L1, 0));
    const Kin c2 = BodyPoint(E, p2, w2, al2, Vec2(a2, 0));
    link1.frames.push_back({c1.x, c1.v, c1.a, p1, w1, al1, O.x, E.x});
    link2.frames.push_back({c2.x, c2.v, c2.a, p2, w2, al2, E.x, E.x + 0.3 * U(p2)});
    // Closed form (Lagrange, absolute angles): τ2 on link 2 at the elbow, τ1 on link 1 at O.
    const double c = std::cos(p2 - p1), s = std::sin(p2 - p1);
    const double t2 = (I2 + m2 * a2 * a2) * al2 + m2 * L1 * a2 * (c * al1 + s * w1 * w1) +
                      m2 * g * a2 * std::cos(p2);
    const double t1 = t2 + (I1 + m1 * a1 * a1 + m2 * L1 * L1) * al1 +
                      m2 * L1 * a2 * (c * al2 - s * w2 * w2) + (m1 * a1 + m2 * L1) * g * std::cos(p1);
    // Forces: elbow on link 2 = m2 (a_c2 + g ŷ); pivot on link 1 = m1 (a_c1 + g ŷ) + that.
    const Vec2 gy(0, g);
    const Vec2 f2f = m2 * (c2.a + gy), f1f = m1 * (c1.a + gy) + f2f;
    tau1.push_back(t1);
    tau2.push_back(t2);
    r1.push_back(f1f);
    r2.push_back(f2f);
    in.foot_load.push_back(GroundLoad{});
  }
  in.segments = {link2, link1};
  const MultibodySolution mb = MultibodyInverseDynamics(in);
  const ChainLoads ne = NewtonEulerFootUp(in);
  ASSERT_EQ(mb.loads.joints.size(), 2u);
  for (std::size_t i = 0; i < in.time_s.size(); ++i) {
    for (const ChainLoads* l : {&mb.loads, &ne}) {
      EXPECT_NEAR(l->joints[0][i].moment, tau2[i], 1e-6 * (1 + std::abs(tau2[i])));
      EXPECT_NEAR(l->joints[1][i].moment, tau1[i], 1e-6 * (1 + std::abs(tau1[i])));
      EXPECT_LT((l->joints[0][i].force - r2[i]).norm(), 1e-6 * (1 + r2[i].norm()));
      EXPECT_LT((l->joints[1][i].force - r1[i]).norm(), 1e-6 * (1 + r1[i].norm()));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// (b) A walking-like rigid 4-segment chain (hat, thigh, leg, foot) with a ground load: the
// multipliers equal Newton–Euler's loads and the constraint accelerations the measured ones.
ChainInput RigidWalkingChain() {
  ChainInput in;
  const Sine hx{0.0, 0.03, 6.0, 0.0}, hy{0.9, 0.02, 12.0, 0.5};
  const Sine ph_hat{M_PI / 2, 0.05, 6.0, 0.2}, ph_th{M_PI / 2 + 0.1, 0.4, 6.0, 0.0},
      ph_leg{M_PI / 2 - 0.1, 0.6, 6.0, -0.7}, ph_ft{0.1, 0.3, 6.0, 1.0};
  const double v = 1.3;  // forward speed
  SegmentTrack hat{"hat", 19.2, 1.04, {}}, thigh{"thigh", 5.67, 0.0535, {}},
      leg{"leg", 2.66, 0.035, {}}, foot{"foot", 0.79, 0.0028, {}};
  for (int i = 0; i < 50; ++i) {
    const double t = i / 50.0;
    in.time_s.push_back(t);
    const Kin H{{v * t + hx.v(t), hy.v(t)}, {v + hx.d(t), hy.d(t)}, {hx.dd(t), hy.dd(t)}};
    auto ang = [&](const Sine& s) { return std::array<double, 3>{s.v(t), s.d(t), s.dd(t)}; };
    const auto a_hat = ang(ph_hat), a_th = ang(ph_th), a_leg = ang(ph_leg), a_ft = ang(ph_ft);
    // Segment axes point distal -> proximal (conventions.md): the distal joint is at −L.
    const Kin c_hat = BodyPoint(H, a_hat[0], a_hat[1], a_hat[2], Vec2(0.26, 0.01));
    const Kin sh = BodyPoint(H, a_hat[0], a_hat[1], a_hat[2], Vec2(0.5, 0.0));
    const Kin c_th = BodyPoint(H, a_th[0], a_th[1], a_th[2], Vec2(-0.136, 0.005));
    const Kin K = BodyPoint(H, a_th[0], a_th[1], a_th[2], Vec2(-0.314, 0.0));
    const Kin c_leg = BodyPoint(K, a_leg[0], a_leg[1], a_leg[2], Vec2(-0.182, -0.004));
    const Kin A = BodyPoint(K, a_leg[0], a_leg[1], a_leg[2], Vec2(-0.421, 0.0));
    const Kin c_ft = BodyPoint(A, a_ft[0], a_ft[1], a_ft[2], Vec2(0.03, -0.05));
    const Kin M = BodyPoint(A, a_ft[0], a_ft[1], a_ft[2], Vec2(0.12, -0.07));
    hat.frames.push_back({c_hat.x, c_hat.v, c_hat.a, a_hat[0], a_hat[1], a_hat[2], sh.x, H.x});
    thigh.frames.push_back({c_th.x, c_th.v, c_th.a, a_th[0], a_th[1], a_th[2], H.x, K.x});
    leg.frames.push_back({c_leg.x, c_leg.v, c_leg.a, a_leg[0], a_leg[1], a_leg[2], K.x, A.x});
    foot.frames.push_back({c_ft.x, c_ft.v, c_ft.a, a_ft[0], a_ft[1], a_ft[2], A.x, M.x});
    GroundLoad gl;
    gl.force = {80.0 * std::sin(5 * t), 300 + 250 * std::sin(3 * t)};
    gl.cop = {A.x.x() + 0.05, 0.0};
    gl.moment_origin = Cross(gl.cop, gl.force) + 1.5;  // with a free moment
    gl.contact = true;
    in.foot_load.push_back(gl);
  }
  in.segments = {foot, leg, thigh, hat};
  return in;
}

TEST(Multibody, AgreesWithNewtonEulerOnRigidChainKinematics) {
  const ChainInput in = RigidWalkingChain();
  const MultibodySolution mb = MultibodyInverseDynamics(in);
  const ChainLoads ne = NewtonEulerFootUp(in);
  ASSERT_EQ(mb.loads.joints.size(), 3u);
  ASSERT_EQ(ne.joints.size(), 3u);
  double worst = 0.0;
  for (std::size_t i = 0; i < in.time_s.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      const JointLoad& a = mb.loads.joints[j][i];
      const JointLoad& b = ne.joints[j][i];
      const double scale = 1.0 + b.force.norm() + std::abs(b.moment);
      worst = std::max(worst, ((a.force - b.force).norm() + std::abs(a.moment - b.moment)) / scale);
    }
    const JointLoad& ra = mb.loads.hat_residual[i];
    const JointLoad& rb = ne.hat_residual[i];
    worst = std::max(worst, ((ra.force - rb.force).norm() + std::abs(ra.moment - rb.moment)) /
                                (1.0 + rb.force.norm() + std::abs(rb.moment)));
    // The accelerations the constraints imply are the measured ones.
    for (int b = 0; b < 4; ++b) {
      const SegmentState& s = in.segments[b].frames[i];
      EXPECT_NEAR(mb.accelerations[i](3 * b), s.com_acc.x(), 1e-9);
      EXPECT_NEAR(mb.accelerations[i](3 * b + 1), s.com_acc.y(), 1e-9);
      EXPECT_NEAR(mb.accelerations[i](3 * b + 2), s.alpha, 1e-9);
    }
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace sagitta::dynamics
