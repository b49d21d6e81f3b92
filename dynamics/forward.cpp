#include "dynamics/forward.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/error.h"
#include "kinematics/spline.h"

namespace sagitta::dynamics {
namespace {

Vec2 Perp(const Vec2& s) { return Vec2(-s.y(), s.x()); }
Vec2 Rot(double phi, const Vec2& v) { return Eigen::Rotation2Dd(phi) * v; }

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Model {
  int nb = 0;
  std::vector<double> mass, inertia;
  // Body-fixed joint vectors of joint j: on body j (its proximal point) and on body j+1.
  std::vector<Vec2> sa, sb;
};

// Piecewise-linear interpolation of frame samples at time t.
double Lerp(const std::vector<double>& t, const std::vector<double>& v, double x) {
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  std::size_t k = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - t.begin(), 1, t.size() - 1));
  const double w = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - w) * v[k - 1] + w * v[k];
}

}  // namespace

void ForwardOptions::Check() const {
  SAGITTA_CHECK_OPTION(substeps >= 1, "forward_substeps", substeps, ">= 1");
  SAGITTA_CHECK_OPTION(baumgarte_rate >= 0.0, "baumgarte_rate", baumgarte_rate, ">= 0");
}

ForwardResult SimulateForward(const ChainInput& in, const ChainLoads& loads,
                              std::size_t first, std::size_t last, const ForwardOptions& options) {
  options.Check();
  ValidateChain(in);
  const std::size_t nf = in.time_s.size();
  SAGITTA_CHECK(first < last && last < nf, "bad span ", first, "..", last);
  Model mdl;
  mdl.nb = static_cast<int>(in.segments.size());
  SAGITTA_CHECK(mdl.nb >= 2, "forward simulation needs at least 2 segments");
  const int nj = mdl.nb - 1;
  SAGITTA_CHECK(static_cast<int>(loads.joints.size()) >= nj);
  const bool has_hat = in.segments.back().name == "hat";
  SAGITTA_CHECK(!has_hat || loads.hat_residual.size() == nf);
  SAGITTA_CHECK(has_hat || static_cast<int>(loads.joints.size()) == mdl.nb);
  for (const SegmentTrack& s : in.segments) {
    mdl.mass.push_back(s.mass_kg);
    mdl.inertia.push_back(s.inertia_kgm2);
  }
  for (int j = 0; j < nj; ++j) {
    std::vector<double> ax, ay, bx, by;
    for (std::size_t i = 0; i < nf; ++i) {
      const SegmentState& a = in.segments[j].frames[i];
      const SegmentState& b = in.segments[j + 1].frames[i];
      const Vec2 la = Rot(-a.angle, a.proximal - a.com), lb = Rot(-b.angle, a.proximal - b.com);
      ax.push_back(la.x()), ay.push_back(la.y()), bx.push_back(lb.x()), by.push_back(lb.y());
    }
    mdl.sa.emplace_back(Median(ax), Median(ay));
    mdl.sb.emplace_back(Median(bx), Median(by));
  }
  const int n = 3 * mdl.nb;
  const int m = 2 * nj + 3;
  const bool foot_guided = options.guided == GuidedSegment::kFoot;
  const int r = foot_guided ? 0 : mdl.nb - 1;  // guided body
  const int top = mdl.nb - 1;
  // Body-fixed vector CM -> proximal point of the top body (where the hip load acts).
  Vec2 top_prox = Vec2::Zero();
  {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < nf; ++i) {
      const SegmentState& s = in.segments[top].frames[i];
      const Vec2 l = Rot(-s.angle, s.proximal - s.com);
      x.push_back(l.x()), y.push_back(l.y());
    }
    top_prox = Vec2(Median(x), Median(y));
  }
  // Load on the top body from the part of the body above the chain (used when the foot is
  // guided): force and moment about the top body's CM (hat) or at its proximal joint.
  std::vector<double> tfx, tfy, tm;
  for (std::size_t i = 0; i < nf; ++i) {
    const JointLoad& l = has_hat ? loads.hat_residual[i] : loads.joints[top][i];
    tfx.push_back(l.force.x()), tfy.push_back(l.force.y()), tm.push_back(l.moment);
  }

  // Root guide: cubic splines of the measured CM position and (unwrapped) angle.
  std::vector<double> rx, ry, rphi;
  for (std::size_t i = 0; i < nf; ++i) {
    const SegmentState& s = in.segments[r].frames[i];
    rx.push_back(s.com.x());
    ry.push_back(s.com.y());
    double phi = s.angle;
    if (!rphi.empty()) phi = rphi.back() + std::remainder(phi - rphi.back(), 2 * M_PI);
    rphi.push_back(phi);
  }
  const CubicSpline gx(in.time_s, rx), gy(in.time_s, ry), gphi(in.time_s, rphi);
  std::vector<std::vector<double>> mom(nj);
  for (int j = 0; j < nj; ++j) {
    for (const JointLoad& l : loads.joints[j]) mom[j].push_back(l.moment);
  }
  std::vector<double> lfx, lfy, lm0;
  for (const GroundLoad& g : in.foot_load) {
    lfx.push_back(g.force.x());
    lfy.push_back(g.force.y());
    lm0.push_back(g.moment_origin);
  }

  const double a = options.baumgarte_rate;
  // Accelerations of state (q, qd) at time t.
  auto accel = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                   double* violation) -> Eigen::VectorXd {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
    for (int b = 0; b < mdl.nb; ++b) {
      K(3 * b, 3 * b) = K(3 * b + 1, 3 * b + 1) = mdl.mass[b];
      K(3 * b + 2, 3 * b + 2) = mdl.inertia[b];
      rhs(3 * b + 1) = -mdl.mass[b] * in.gravity;
    }
    for (int j = 0; j < nj; ++j) {  // joint moments: +M on the distal body, −M on the proximal
      const double mj = Lerp(in.time_s, mom[j], t);
      rhs(3 * j + 2) += mj;
      rhs(3 * (j + 1) + 2) -= mj;
    }
    const Vec2 f(Lerp(in.time_s, lfx, t), Lerp(in.time_s, lfy, t));
    rhs.segment<2>(0) += f;
    rhs(2) += Lerp(in.time_s, lm0, t) - Cross(q.segment<2>(0), f);
    if (foot_guided) {
      const Vec2 ft(Lerp(in.time_s, tfx, t), Lerp(in.time_s, tfy, t));
      double mt = Lerp(in.time_s, tm, t);
      if (!has_hat) mt += Cross(Rot(q(3 * top + 2), top_prox), ft);  // moved to the CM
      rhs.segment<2>(3 * top) += ft;
      rhs(3 * top + 2) += mt;
    }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
    Eigen::VectorXd phi(m), gam(m);
    for (int j = 0; j < nj; ++j) {
      const Vec2 sa = Rot(q(3 * j + 2), mdl.sa[j]);
      const Vec2 sb = Rot(q(3 * (j + 1) + 2), mdl.sb[j]);
      J.block<2, 2>(2 * j, 3 * j).setIdentity();
      J.block<2, 1>(2 * j, 3 * j + 2) = Perp(sa);
      J.block<2, 2>(2 * j, 3 * (j + 1)) = -Eigen::Matrix2d::Identity();
      J.block<2, 1>(2 * j, 3 * (j + 1) + 2) = -Perp(sb);
      phi.segment<2>(2 * j) = q.segment<2>(3 * j) + sa - q.segment<2>(3 * (j + 1)) - sb;
      const double wa = qd(3 * j + 2), wb = qd(3 * (j + 1) + 2);
      gam.segment<2>(2 * j) = sa * wa * wa - sb * wb * wb;
    }
    const Eigen::Vector3d qm(gx.Value(t), gy.Value(t), gphi.Value(t));
    const Eigen::Vector3d vm(gx.FirstDerivative(t), gy.FirstDerivative(t),
                             gphi.FirstDerivative(t));
    const Eigen::Vector3d am(gx.SecondDerivative(t), gy.SecondDerivative(t),
                             gphi.SecondDerivative(t));
    J.block<3, 3>(2 * nj, 3 * r).setIdentity();
    phi.segment<3>(2 * nj) = q.segment<3>(3 * r) - qm;
    gam.segment<3>(2 * nj) = am;
    Eigen::VectorXd phid = J * qd;
    phid.segment<3>(2 * nj) -= vm;
    K.topRightCorner(n, m) = J.transpose();
    K.bottomLeftCorner(m, n) = J;
    rhs.tail(m) = gam - 2 * a * phid - a * a * phi;
    if (violation != nullptr) {
      for (int j = 0; j < nj; ++j) *violation = std::max(*violation, phi.segment<2>(2 * j).norm());
    }
    return Eigen::PartialPivLU<Eigen::MatrixXd>(K).solve(rhs).head(n);
  };

  // Initial state: the measured guided pose and segment angles, with the chain rebuilt from the
  // guided body with the rigid body-fixed vectors (so the constraints hold), rigid velocities.
  Eigen::VectorXd q(n), qd(n);
  {
    const std::size_t i = first;
    for (int b = 0; b < mdl.nb; ++b) {
      q(3 * b + 2) = in.segments[b].frames[i].angle;
      qd(3 * b + 2) = in.segments[b].frames[i].omega;
    }
    q.segment<2>(3 * r) = in.segments[r].frames[i].com;
    qd.segment<2>(3 * r) = in.segments[r].frames[i].com_vel;
    for (int j = r - 1; j >= 0; --j) {  // downward from the guided body
      const Vec2 sb = Rot(q(3 * (j + 1) + 2), mdl.sb[j]);
      const Vec2 sa = Rot(q(3 * j + 2), mdl.sa[j]);
      const Vec2 p = q.segment<2>(3 * (j + 1)) + sb;
      const Vec2 vp = qd.segment<2>(3 * (j + 1)) + qd(3 * (j + 1) + 2) * Perp(sb);
      q.segment<2>(3 * j) = p - sa;
      qd.segment<2>(3 * j) = vp - qd(3 * j + 2) * Perp(sa);
    }
    for (int j = r; j < nj; ++j) {  // upward from the guided body
      const Vec2 sa = Rot(q(3 * j + 2), mdl.sa[j]);
      const Vec2 sb = Rot(q(3 * (j + 1) + 2), mdl.sb[j]);
      const Vec2 p = q.segment<2>(3 * j) + sa;
      const Vec2 vp = qd.segment<2>(3 * j) + qd(3 * j + 2) * Perp(sa);
      q.segment<2>(3 * (j + 1)) = p - sb;
      qd.segment<2>(3 * (j + 1)) = vp - qd(3 * (j + 1) + 2) * Perp(sb);
    }
  }
  ForwardResult res;
  res.first_frame = first;
  res.last_frame = last;
  res.angle_error_rad.assign(nj, {});
  res.max_abs_error_deg.assign(nj, 0.0);
  auto record = [&](std::size_t i) {
    for (int j = 0; j < nj; ++j) {
      const double sim = q(3 * (j + 1) + 2) - q(3 * j + 2);
      const double meas = in.segments[j + 1].frames[i].angle - in.segments[j].frames[i].angle;
      const double e = std::remainder(sim - meas, 2 * M_PI);
      res.angle_error_rad[j].push_back(e);
      res.max_abs_error_deg[j] = std::max(res.max_abs_error_deg[j], std::abs(e) * 180 / M_PI);
    }
  };
  record(first);
  double viol = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double t0 = in.time_s[i];
    const double h = (in.time_s[i + 1] - t0) / options.substeps;
    for (int s = 0; s < options.substeps; ++s) {
      const double t = t0 + s * h;
      const Eigen::VectorXd k1v = accel(t, q, qd, &viol), k1q = qd;
      const Eigen::VectorXd q2 = q + 0.5 * h * k1q, qd2 = qd + 0.5 * h * k1v;
      const Eigen::VectorXd k2v = accel(t + 0.5 * h, q2, qd2, nullptr), k2q = qd2;
      const Eigen::VectorXd q3 = q + 0.5 * h * k2q, qd3 = qd + 0.5 * h * k2v;
      const Eigen::VectorXd k3v = accel(t + 0.5 * h, q3, qd3, nullptr), k3q = qd3;
      const Eigen::VectorXd q4 = q + h * k3q, qd4 = qd + h * k3v;
      const Eigen::VectorXd k4v = accel(t + h, q4, qd4, nullptr), k4q = qd4;
      q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    SAGITTA_CHECK(q.allFinite() && qd.allFinite(), "forward simulation diverged at frame ", i + 1);
    record(i + 1);
  }
  res.max_constraint_violation_m = viol;
  return res;
}

}  // namespace sagitta::dynamics
