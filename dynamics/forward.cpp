#include "dynamics/forward.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/error.h"
#include "core/statistics.h"
#include "dynamics/newton_euler.h"
#include "kinematics/spline.h"

namespace sagitta::dynamics {
namespace {

using Eigen::VectorXd;

Vec2 Perp(const Vec2& s) { return Vec2(-s.y(), s.x()); }
Vec2 Rot(double phi, const Vec2& v) { return Eigen::Rotation2Dd(phi) * v; }

// Piecewise-linear interpolation of frame samples at time t.
double Lerp(const std::vector<double>& t, const std::vector<double>& v, double x) {
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  std::size_t k = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - t.begin(), 1, t.size() - 1));
  const double w = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - w) * v[k - 1] + w * v[k];
}

std::vector<double> Unwrapped(std::vector<double> phi) {
  for (std::size_t i = 1; i < phi.size(); ++i) {
    phi[i] = phi[i - 1] + std::remainder(phi[i] - phi[i - 1], 2 * M_PI);
  }
  return phi;
}

// Quintic Hermite interpolation of a trajectory through its values, first and second derivatives
// at the knots: C2, and at every knot the reference has exactly the kinematics' own position,
// velocity and acceleration. (An interpolating cubic spline of tabulated data, e.g. Winter's A.3
// rounded to 1 mm and 0.1°, has second derivatives that alternate by ±10 m/s² between frames at
// 70 Hz: the rounding divided by dt².) Outside the knots the end pieces are extended.
class QuinticHermite {
 public:
  QuinticHermite() = default;
  QuinticHermite(const std::vector<double>& t, const std::vector<double>& y,
                 const std::vector<double>& v, const std::vector<double>& a)
      : t_(t) {
    SAGITTA_CHECK(t.size() >= 2 && y.size() == t.size() && v.size() == t.size() && a.size() == t.size());
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
      const double h = t[i + 1] - t[i];
      Eigen::Matrix<double, 6, 1> c;
      c(0) = y[i], c(1) = h * v[i], c(2) = 0.5 * h * h * a[i];
      const double Y = y[i + 1] - c(0) - c(1) - c(2), V = h * v[i + 1] - c(1) - 2 * c(2),
                   A = h * h * a[i + 1] - 2 * c(2);
      c(3) = 10 * Y - 4 * V + 0.5 * A;
      c(4) = -15 * Y + 7 * V - A;
      c(5) = 6 * Y - 3 * V + 0.5 * A;
      coef_.push_back(c);
    }
  }
  // Value, first and second derivative at t.
  void Eval(double t, double* y, double* v, double* a) const {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const std::size_t k = static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(it - t_.begin(), 1, static_cast<std::ptrdiff_t>(t_.size()) - 1) - 1);
    const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
    const Eigen::Matrix<double, 6, 1>& c = coef_[k];
    *y = c(0) + s * (c(1) + s * (c(2) + s * (c(3) + s * (c(4) + s * c(5)))));
    *v = (c(1) + s * (2 * c(2) + s * (3 * c(3) + s * (4 * c(4) + s * 5 * c(5))))) / h;
    *a = (2 * c(2) + s * (6 * c(3) + s * (12 * c(4) + s * 20 * c(5)))) / (h * h);
  }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Matrix<double, 6, 1>> coef_;
};

// The loads that drive the free chain at one time.
struct Drive {
  std::vector<double> moment;   // per joint, N·m (Winter: on the distal body)
  Vec2 top_force = Vec2::Zero();  // on the top body (used with the foot guided)
  double top_moment = 0.0;        // about the top body's CM (hat) or at its proximal joint
  Vec2 grf = Vec2::Zero();
  double grf_m0 = 0.0;
};

// Deliberate errors, for the stability analysis.
struct Perturbation {
  int body = -1;           // initial angle error on this body
  double angle_rad = 0.0;
  int joint = -1;          // constant moment error on this joint
  double moment_Nm = 0.0;
};

struct Run {
  std::vector<std::vector<double>> joint_angle;  // simulated, [joint][frame - first]
  double violation = 0.0;
  bool diverged = false;
  std::size_t diverged_frame = 0;
};

class ForwardModel {
 public:
  ForwardModel(const ChainInput& in, const ChainLoads& loads, const ForwardOptions& o)
      : in_(in), opt_(o) {
    const std::size_t nf = in.time_s.size();
    nb_ = static_cast<int>(in.segments.size());
    SAGITTA_CHECK(nb_ >= 2, "forward simulation needs at least 2 segments");
    nj_ = nb_ - 1;
    has_hat_ = in.segments.back().name == "hat";
    SAGITTA_CHECK(static_cast<int>(loads.joints.size()) >= nj_);
    SAGITTA_CHECK(!has_hat_ || loads.hat_residual.size() == nf);
    SAGITTA_CHECK(has_hat_ || static_cast<int>(loads.joints.size()) == nb_);
    for (const SegmentTrack& s : in.segments) {
      mass_.push_back(s.mass_kg);
      inertia_.push_back(s.inertia_kgm2);
    }
    // Rigid body-fixed joint vectors: the median over the trial of the measured ones.
    for (int j = 0; j < nj_; ++j) {
      std::vector<double> ax, ay, bx, by;
      for (std::size_t i = 0; i < nf; ++i) {
        const SegmentState& a = in.segments[j].frames[i];
        const SegmentState& b = in.segments[j + 1].frames[i];
        const Vec2 la = Rot(-a.angle, a.proximal - a.com), lb = Rot(-b.angle, a.proximal - b.com);
        ax.push_back(la.x()), ay.push_back(la.y()), bx.push_back(lb.x()), by.push_back(lb.y());
      }
      sa_.emplace_back(UpperMedian(ax), UpperMedian(ay));
      sb_.emplace_back(UpperMedian(bx), UpperMedian(by));
    }
    top_ = nb_ - 1;
    {
      std::vector<double> x, y;
      for (std::size_t i = 0; i < nf; ++i) {
        const SegmentState& s = in.segments[top_].frames[i];
        const Vec2 l = Rot(-s.angle, s.proximal - s.com);
        x.push_back(l.x()), y.push_back(l.y());
      }
      top_prox_ = Vec2(UpperMedian(x), UpperMedian(y));
    }
    foot_guided_ = o.guided == GuidedSegment::kFoot;
    r_ = foot_guided_ ? 0 : nb_ - 1;
    // Reference: every segment's angle and the guided segment's CM through the kinematics' own
    // values and derivatives.
    for (int b = 0; b < nb_; ++b) {
      std::vector<double> phi, om, al;
      for (const SegmentState& s : in.segments[b].frames) {
        phi.push_back(s.angle), om.push_back(s.omega), al.push_back(s.alpha);
      }
      phi_.emplace_back(in.time_s, Unwrapped(phi), om, al);
    }
    std::vector<double> rx, ry, rvx, rvy, rax, ray;
    for (const SegmentState& s : in.segments[r_].frames) {
      rx.push_back(s.com.x()), ry.push_back(s.com.y());
      rvx.push_back(s.com_vel.x()), rvy.push_back(s.com_vel.y());
      rax.push_back(s.com_acc.x()), ray.push_back(s.com_acc.y());
    }
    gx_ = QuinticHermite(in.time_s, rx, rvx, rax);
    gy_ = QuinticHermite(in.time_s, ry, rvy, ray);
    for (const GroundLoad& g : in.foot_load) {
      lfx_.push_back(g.force.x());
      lfy_.push_back(g.force.y());
      lm0_.push_back(g.moment_origin);
    }
    // Given loads, splined (used with kGivenLoads and for comparison).
    given_moment_.resize(nj_);
    for (int j = 0; j < nj_; ++j) {
      for (const JointLoad& l : loads.joints[j]) given_moment_[j].push_back(l.moment);
      mom_.emplace_back(in.time_s, given_moment_[j]);
    }
    std::vector<double> tfx, tfy, tm;
    for (std::size_t i = 0; i < nf; ++i) {
      const JointLoad& l = has_hat_ ? loads.hat_residual[i] : loads.joints[top_][i];
      tfx.push_back(l.force.x()), tfy.push_back(l.force.y()), tm.push_back(l.moment);
    }
    tfx_ = CubicSpline(in.time_s, tfx);
    tfy_ = CubicSpline(in.time_s, tfy);
    tm_ = CubicSpline(in.time_s, tm);
  }

  int bodies() const { return nb_; }
  int joints() const { return nj_; }
  int guided() const { return r_; }
  const std::vector<std::vector<double>>& given_moment() const { return given_moment_; }

  // Rigid chain state at t from segment angles (φ, ω, α per body; the guided body's are taken
  // from its reference) and the guided body's reference CM: q, q̇, q̈ (3 per body).
  void Assemble(double t, std::vector<double> phi, std::vector<double> om, std::vector<double> al,
                VectorXd* q, VectorXd* qd, VectorXd* qdd) const {
    const int n = 3 * nb_;
    q->resize(n), qd->resize(n), qdd->resize(n);
    phi_[r_].Eval(t, &phi[r_], &om[r_], &al[r_]);
    for (int b = 0; b < nb_; ++b) (*q)(3 * b + 2) = phi[b], (*qd)(3 * b + 2) = om[b], (*qdd)(3 * b + 2) = al[b];
    Guide(t, q, qd, qdd);
    // A body point P = c_b + A(φ_b) s': velocity ċ + ω ⊥s, acceleration c̈ + α ⊥s − ω² s.
    auto point = [&](int b, const Vec2& body_vec, Vec2* p, Vec2* v, Vec2* a) {
      const Vec2 s = Rot(phi[b], body_vec);
      *p = q->segment<2>(3 * b) + s;
      *v = qd->segment<2>(3 * b) + om[b] * Perp(s);
      *a = qdd->segment<2>(3 * b) + al[b] * Perp(s) - om[b] * om[b] * s;
    };
    auto place = [&](int b, const Vec2& body_vec, const Vec2& p, const Vec2& v, const Vec2& a) {
      const Vec2 s = Rot(phi[b], body_vec);
      q->segment<2>(3 * b) = p - s;
      qd->segment<2>(3 * b) = v - om[b] * Perp(s);
      qdd->segment<2>(3 * b) = a - al[b] * Perp(s) + om[b] * om[b] * s;
    };
    Vec2 p, v, a;
    for (int j = r_ - 1; j >= 0; --j) {  // downward from the guided body
      point(j + 1, sb_[j], &p, &v, &a);
      place(j, sa_[j], p, v, a);
    }
    for (int j = r_; j < nj_; ++j) {  // upward
      point(j, sa_[j], &p, &v, &a);
      place(j + 1, sb_[j], p, v, a);
    }
  }

  // The guided body's reference CM position, velocity, acceleration at t into q, q̇, q̈.
  void Guide(double t, VectorXd* q, VectorXd* qd, VectorXd* qdd) const {
    gx_.Eval(t, &(*q)(3 * r_), &(*qd)(3 * r_), &(*qdd)(3 * r_));
    gy_.Eval(t, &(*q)(3 * r_ + 1), &(*qd)(3 * r_ + 1), &(*qdd)(3 * r_ + 1));
  }

  void Reference(double t, VectorXd* q, VectorXd* qd, VectorXd* qdd) const {
    std::vector<double> phi(nb_), om(nb_), al(nb_);
    for (int b = 0; b < nb_; ++b) phi_[b].Eval(t, &phi[b], &om[b], &al[b]);
    Assemble(t, phi, om, al, q, qd, qdd);
  }

  Drive DriveAt(double t) const {
    Drive d;
    d.grf = Vec2(Lerp(in_.time_s, lfx_, t), Lerp(in_.time_s, lfy_, t));
    d.grf_m0 = Lerp(in_.time_s, lm0_, t);
    d.moment.resize(nj_);
    if (opt_.drive == ForwardDrive::kGivenLoads) {
      for (int j = 0; j < nj_; ++j) d.moment[j] = mom_[j].Value(t);
      d.top_force = Vec2(tfx_.Value(t), tfy_.Value(t));
      d.top_moment = tm_.Value(t);
      return d;
    }
    // Newton–Euler foot up on the rigid reference motion at t, with the same ground load the
    // simulation applies: the loads under which the reference is an exact solution.
    VectorXd q, qd, qdd;
    Reference(t, &q, &qd, &qdd);
    ChainInput one;
    one.time_s = {t};
    one.gravity = in_.gravity;
    GroundLoad g;
    g.force = d.grf;
    g.moment_origin = d.grf_m0;
    one.foot_load = {g};
    for (int b = 0; b < nb_; ++b) {
      SegmentTrack s;
      s.name = in_.segments[b].name;
      s.mass_kg = mass_[b];
      s.inertia_kgm2 = inertia_[b];
      SegmentState f;
      f.com = q.segment<2>(3 * b), f.com_vel = qd.segment<2>(3 * b), f.com_acc = qdd.segment<2>(3 * b);
      f.angle = q(3 * b + 2), f.omega = qd(3 * b + 2), f.alpha = qdd(3 * b + 2);
      const Vec2 prox = b < nj_ ? sa_[b] : (has_hat_ ? Vec2::Zero() : top_prox_);
      f.proximal = f.com + Rot(f.angle, prox);
      f.distal = f.com;  // not used foot up
      s.frames = {f};
      one.segments.push_back(std::move(s));
    }
    const ChainLoads l = NewtonEulerFootUp(one);
    for (int j = 0; j < nj_; ++j) d.moment[j] = l.joints[j][0].moment;
    const JointLoad& tl = has_hat_ ? l.hat_residual[0] : l.joints[top_][0];
    d.top_force = tl.force;
    d.top_moment = tl.moment;
    return d;
  }

  // q̈ of state (q, q̇) at time t under the loads d.
  VectorXd Accel(double t, const VectorXd& q, const VectorXd& qd, const Drive& d,
                 const Perturbation& pert, double* violation) const {
    const int n = 3 * nb_, m = 2 * nj_ + 3;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    VectorXd rhs = VectorXd::Zero(n + m);
    for (int b = 0; b < nb_; ++b) {
      K(3 * b, 3 * b) = K(3 * b + 1, 3 * b + 1) = mass_[b];
      K(3 * b + 2, 3 * b + 2) = inertia_[b];
      rhs(3 * b + 1) = -mass_[b] * in_.gravity;
    }
    for (int j = 0; j < nj_; ++j) {  // joint moments: +M on the distal body, −M on the proximal
      const double mj = d.moment[j] + (j == pert.joint ? pert.moment_Nm : 0.0);
      rhs(3 * j + 2) += mj;
      rhs(3 * (j + 1) + 2) -= mj;
    }
    rhs.segment<2>(0) += d.grf;
    rhs(2) += d.grf_m0 - Cross(q.segment<2>(0), d.grf);
    if (foot_guided_) {
      double mt = d.top_moment;
      // The hip load acts at the hip, a point of the thigh: its moment about the CM follows it.
      if (!has_hat_) mt += Cross(Rot(q(3 * top_ + 2), top_prox_), d.top_force);
      rhs.segment<2>(3 * top_) += d.top_force;
      rhs(3 * top_ + 2) += mt;
    }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
    VectorXd phi(m), gam(m);
    for (int j = 0; j < nj_; ++j) {
      const Vec2 sa = Rot(q(3 * j + 2), sa_[j]);
      const Vec2 sb = Rot(q(3 * (j + 1) + 2), sb_[j]);
      J.block<2, 2>(2 * j, 3 * j).setIdentity();
      J.block<2, 1>(2 * j, 3 * j + 2) = Perp(sa);
      J.block<2, 2>(2 * j, 3 * (j + 1)) = -Eigen::Matrix2d::Identity();
      J.block<2, 1>(2 * j, 3 * (j + 1) + 2) = -Perp(sb);
      phi.segment<2>(2 * j) = q.segment<2>(3 * j) + sa - q.segment<2>(3 * (j + 1)) - sb;
      const double wa = qd(3 * j + 2), wb = qd(3 * (j + 1) + 2);
      gam.segment<2>(2 * j) = sa * wa * wa - sb * wb * wb;
    }
    Eigen::Vector3d qm, vm, am;
    gx_.Eval(t, &qm(0), &vm(0), &am(0));
    gy_.Eval(t, &qm(1), &vm(1), &am(1));
    phi_[r_].Eval(t, &qm(2), &vm(2), &am(2));
    J.block<3, 3>(2 * nj_, 3 * r_).setIdentity();
    phi.segment<3>(2 * nj_) = q.segment<3>(3 * r_) - qm;
    gam.segment<3>(2 * nj_) = am;
    VectorXd phid = J * qd;
    phid.segment<3>(2 * nj_) -= vm;
    K.topRightCorner(n, m) = J.transpose();
    K.bottomLeftCorner(m, n) = J;
    const double a = opt_.baumgarte_rate;
    rhs.tail(m) = gam - 2 * a * phid - a * a * phi;
    if (violation != nullptr) {
      for (int j = 0; j < nj_; ++j) *violation = std::max(*violation, phi.segment<2>(2 * j).norm());
    }
    return Eigen::PartialPivLU<Eigen::MatrixXd>(K).solve(rhs).head(n);
  }

  // RK4 over frames [first, last] from the reference state at `first` (perturbed if asked).
  Run Simulate(std::size_t first, std::size_t last, const Perturbation& pert) const {
    std::vector<double> phi(nb_), om(nb_), al(nb_);
    const double t0 = in_.time_s[first];
    for (int b = 0; b < nb_; ++b) phi_[b].Eval(t0, &phi[b], &om[b], &al[b]);
    if (pert.body >= 0) phi[pert.body] += pert.angle_rad;
    VectorXd q, qd, qdd;
    Assemble(t0, phi, om, al, &q, &qd, &qdd);
    Run run;
    run.joint_angle.assign(nj_, {});
    auto record = [&]() {
      for (int j = 0; j < nj_; ++j) run.joint_angle[j].push_back(q(3 * (j + 1) + 2) - q(3 * j + 2));
    };
    record();
    for (std::size_t i = first; i < last; ++i) {
      const double ti = in_.time_s[i];
      const double h = (in_.time_s[i + 1] - ti) / opt_.substeps;
      for (int s = 0; s < opt_.substeps; ++s) {
        const double t = ti + s * h;
        const Drive d0 = DriveAt(t), dh = DriveAt(t + 0.5 * h), d1 = DriveAt(t + h);
        const VectorXd k1v = Accel(t, q, qd, d0, pert, &run.violation), k1q = qd;
        const VectorXd q2 = q + 0.5 * h * k1q, qd2 = qd + 0.5 * h * k1v;
        const VectorXd k2v = Accel(t + 0.5 * h, q2, qd2, dh, pert, nullptr), k2q = qd2;
        const VectorXd q3 = q + 0.5 * h * k2q, qd3 = qd + 0.5 * h * k2v;
        const VectorXd k3v = Accel(t + 0.5 * h, q3, qd3, dh, pert, nullptr), k3q = qd3;
        const VectorXd q4 = q + h * k3q, qd4 = qd + h * k3v;
        const VectorXd k4v = Accel(t + h, q4, qd4, d1, pert, nullptr), k4q = qd4;
        q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
        qd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
      if (!q.allFinite() || !qd.allFinite()) {
        run.diverged = true;
        run.diverged_frame = i + 1;
        return run;
      }
      record();
    }
    return run;
  }

  // Max Re(eig) of the free chain's linearisation at time t (loads held at their values at t).
  double GrowthRate(double t) const {
    std::vector<int> fr;
    for (int b = 0; b < nb_; ++b) {
      if (b != r_) fr.push_back(b);
    }
    const int k = static_cast<int>(fr.size());
    std::vector<double> phi(nb_), om(nb_), al(nb_);
    for (int b = 0; b < nb_; ++b) phi_[b].Eval(t, &phi[b], &om[b], &al[b]);
    const Drive d = DriveAt(t);
    auto f = [&](const std::vector<double>& p, const std::vector<double>& w) {
      VectorXd q, qd, qdd;
      Assemble(t, p, w, al, &q, &qd, &qdd);
      const VectorXd acc = Accel(t, q, qd, d, Perturbation{}, nullptr);
      VectorXd out(k);
      for (int c = 0; c < k; ++c) out(c) = acc(3 * fr[c] + 2);
      return out;
    };
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * k, 2 * k);
    A.topRightCorner(k, k).setIdentity();
    constexpr double eps = 1e-6;
    for (int c = 0; c < 2 * k; ++c) {
      std::vector<double> pp = phi, pm = phi, wp = om, wm = om;
      if (c < k) {
        pp[fr[c]] += eps, pm[fr[c]] -= eps;
      } else {
        wp[fr[c - k]] += eps, wm[fr[c - k]] -= eps;
      }
      A.block(k, c, k, 1) = (f(pp, wp) - f(pm, wm)) / (2 * eps);
    }
    const Eigen::EigenSolver<Eigen::MatrixXd> es(A, /*computeEigenvectors=*/false);
    return es.eigenvalues().real().maxCoeff();
  }

 private:
  const ChainInput& in_;
  ForwardOptions opt_;
  int nb_ = 0, nj_ = 0, top_ = 0, r_ = 0;
  bool has_hat_ = false, foot_guided_ = true;
  std::vector<double> mass_, inertia_;
  std::vector<Vec2> sa_, sb_;  // body-fixed joint vectors of joint j on body j and on body j+1
  Vec2 top_prox_ = Vec2::Zero();
  std::vector<QuinticHermite> phi_;
  QuinticHermite gx_, gy_;
  std::vector<double> lfx_, lfy_, lm0_;
  std::vector<std::vector<double>> given_moment_;
  std::vector<CubicSpline> mom_;
  CubicSpline tfx_, tfy_, tm_;
};

// Max over joints of |a − b| per frame of the span, degrees (a diverged run: infinite from then).
std::vector<double> AbsDiffDeg(const Run& a, const Run& b) {
  const std::size_t nf = b.joint_angle.front().size();
  std::vector<double> e(nf, 0.0);
  for (std::size_t i = 0; i < nf; ++i) {
    for (std::size_t j = 0; j < b.joint_angle.size(); ++j) {
      e[i] = i < a.joint_angle[j].size()
                 ? std::max(e[i], std::abs(a.joint_angle[j][i] - b.joint_angle[j][i]) * 180 / M_PI)
                 : std::numeric_limits<double>::infinity();
    }
  }
  return e;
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
  SAGITTA_CHECK(first < last && last < in.time_s.size(), "bad span ", first, "..", last);
  const ForwardModel model(in, loads, options);
  const Run run = model.Simulate(first, last, Perturbation{});
  if (run.diverged) {
    throw ProcessingError(Cat("forward simulation diverged (non-finite state) at frame ", run.diverged_frame));
  }
  const int nj = model.joints();
  ForwardResult res;
  res.first_frame = first;
  res.last_frame = last;
  res.angle_error_rad.assign(nj, {});
  res.max_abs_error_deg.assign(nj, 0.0);
  res.drive_moment_rms_Nm.assign(nj, 0.0);
  for (std::size_t i = first; i <= last; ++i) {
    const Drive d = model.DriveAt(in.time_s[i]);
    for (int j = 0; j < nj; ++j) {
      const double meas = in.segments[j + 1].frames[i].angle - in.segments[j].frames[i].angle;
      const double e = std::remainder(run.joint_angle[j][i - first] - meas, 2 * M_PI);
      res.angle_error_rad[j].push_back(e);
      res.max_abs_error_deg[j] = std::max(res.max_abs_error_deg[j], std::abs(e) * 180 / M_PI);
      const double dm = d.moment[j] - model.given_moment()[j][i];
      res.drive_moment_rms_Nm[j] += dm * dm / static_cast<double>(last - first + 1);
    }
  }
  for (double& v : res.drive_moment_rms_Nm) v = std::sqrt(v);
  res.max_constraint_violation_m = run.violation;
  return res;
}

ForwardStability AnalyseForwardStability(const ChainInput& in, const ChainLoads& loads,
                                         std::size_t first, std::size_t last,
                                         const ForwardOptions& options) {
  options.Check();
  ValidateChain(in);
  SAGITTA_CHECK(first < last && last < in.time_s.size(), "bad span ", first, "..", last);
  ForwardOptions o = options;
  const ForwardModel lin(in, loads, o);
  ForwardStability st;
  for (std::size_t i = first; i <= last; ++i) st.growth_rate_per_s.push_back(lin.GrowthRate(in.time_s[i]));
  st.max_growth_rate_per_s = *std::max_element(st.growth_rate_per_s.begin(), st.growth_rate_per_s.end());
  double integral = 0.0, sum = 0.0;
  for (std::size_t k = 0; k < st.growth_rate_per_s.size(); ++k) {
    sum += st.growth_rate_per_s[k];
    if (k > 0) {
      integral += 0.5 * (st.growth_rate_per_s[k] + st.growth_rate_per_s[k - 1]) *
                  (in.time_s[first + k] - in.time_s[first + k - 1]);
    }
  }
  st.mean_growth_rate_per_s = sum / static_cast<double>(st.growth_rate_per_s.size());
  st.frozen_amplification = std::exp(integral);
  // Error responses of the consistent (rigid inverse dynamics) simulation.
  o.drive = ForwardDrive::kRigidInverseDynamics;
  const ForwardModel model(in, loads, o);
  const Run base = model.Simulate(first, last, Perturbation{});
  if (base.diverged) {
    throw ProcessingError(Cat("forward simulation diverged (non-finite state) at frame ", base.diverged_frame));
  }
  // The response to one perturbation: its max, and the time it first exceeds 1°.
  auto respond = [&](const Perturbation& p, double* gain, double* horizon) {
    const std::vector<double> e = AbsDiffDeg(model.Simulate(first, last, p), base);
    *gain = std::max(*gain, *std::max_element(e.begin(), e.end()));
    double h = in.time_s[last] - in.time_s[first];
    for (std::size_t k = 0; k < e.size(); ++k) {
      if (e[k] > 1.0) {
        h = in.time_s[first + k] - in.time_s[first];
        break;
      }
    }
    *horizon = std::min(*horizon, h);
  };
  st.initial_angle_horizon_s = st.moment_horizon_s = in.time_s[last] - in.time_s[first];
  for (int b = 0; b < model.bodies(); ++b) {
    if (b == model.guided()) continue;
    Perturbation p;
    p.body = b;
    p.angle_rad = 0.01 * M_PI / 180;
    respond(p, &st.initial_angle_gain_deg_per_0p01deg, &st.initial_angle_horizon_s);
  }
  for (int j = 0; j < model.joints(); ++j) {
    Perturbation p;
    p.joint = j;
    p.moment_Nm = 0.1;
    respond(p, &st.moment_gain_deg_per_0p1Nm, &st.moment_horizon_s);
  }
  return st;
}

}  // namespace sagitta::dynamics
