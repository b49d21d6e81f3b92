#include "kinematics/newton_raphson_projection.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "core/error.h"
#include "kinematics/consistent_fit.h"

namespace sagitta {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Axis {
  ModelPoint from, to;
};

// The segment axis (from -> to) of docs/conventions.md.
Axis SegmentAxis(Segment s) {
  using P = ModelPoint;
  switch (s) {
    case Segment::kHat: return {P::kTrochanter, P::kShoulder};
    case Segment::kThigh: return {P::kCondyle, P::kTrochanter};
    case Segment::kLeg: return {P::kMalleolus, P::kCondyle};
    case Segment::kFoot: return {P::kHeel, P::kMetatarsal};
    case Segment::kFarThigh: return {P::kFarCondyle, P::kTrochanter};
    case Segment::kFarLeg: return {P::kFarMalleolus, P::kFarCondyle};
    case Segment::kFarFoot: return {P::kFarHeel, P::kFarMetatarsal};
  }
  return {P::kTrochanter, P::kShoulder};
}

double AxisLength(const Model& model, Segment s) {
  const Geometry& g = model.geometry();
  switch (s) {
    case Segment::kHat: return g.hat_m;
    case Segment::kThigh: return g.near.thigh_m;
    case Segment::kLeg: return g.near.leg_m;
    case Segment::kFoot: return g.near.FootLength();
    case Segment::kFarThigh: return g.far.thigh_m;
    case Segment::kFarLeg: return g.far.leg_m;
    case Segment::kFarFoot: return g.far.FootLength();
  }
  return 0.0;
}

Eigen::Matrix2d Rot(double phi) {
  Eigen::Matrix2d r;
  r << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  return r;
}
// dRot/dphi.
Eigen::Matrix2d RotD(double phi) {
  Eigen::Matrix2d r;
  r << -std::sin(phi), -std::cos(phi), std::cos(phi), -std::sin(phi);
  return r;
}

int IndexOf(ModelPoint p) { return static_cast<int>(p); }

}  // namespace

void ProjectionOptions::Check() const {
  SAGITTA_CHECK_OPTION(max_iterations >= 1, "max_iterations", max_iterations, ">= 1");
  SAGITTA_CHECK_OPTION(tolerance_m > 0.0 && std::isfinite(tolerance_m), "tolerance_m",
                       tolerance_m, "> 0 (metres)");
}

Eigen::Vector2d LocalPoint(const Model& model, int segment_index, ModelPoint p) {
  SAGITTA_CHECK(segment_index >= 0 && segment_index < model.num_segments());
  const Segment s = model.segments()[segment_index].id;
  const Axis axis = SegmentAxis(s);
  const double half = 0.5 * AxisLength(model, s);
  if (p == axis.from) return {-half, 0.0};
  if (p == axis.to) return {half, 0.0};
  const bool near_foot = s == Segment::kFoot && p == ModelPoint::kMalleolus;
  const bool far_foot = s == Segment::kFarFoot && p == ModelPoint::kFarMalleolus;
  SAGITTA_CHECK(near_foot || far_foot, "point ", ModelPointName(p), " is not on segment ",
                SegmentName(s));
  // Foot frame: heel -> metatarsal along +x; beta as in biomodel.h puts the malleolus at
  // heel - a u(-beta).
  const LegGeometry& g = near_foot ? model.geometry().near : model.geometry().far;
  const double beta = std::atan2(g.metatarsal_m * std::sin(g.foot_angle_rad),
                                 g.metatarsal_m * std::cos(g.foot_angle_rad) - g.heel_m);
  return {-half - g.heel_m * std::cos(beta), g.heel_m * std::sin(beta)};
}

Eigen::VectorXd JointConstraints(const Model& model, const Eigen::VectorXd& q_c) {
  SAGITTA_CHECK(q_c.size() == model.num_cartesian_coordinates());
  Eigen::VectorXd phi(model.num_joint_constraints());
  for (int c = 1; c < model.num_segments(); ++c) {
    const SegmentInfo& child = model.segments()[c];
    const int p = child.parent;
    const ModelPoint jp = child.joint_point;
    const Eigen::Vector2d rp = q_c.segment<2>(3 * p) + Rot(q_c[3 * p + 2]) * LocalPoint(model, p, jp);
    const Eigen::Vector2d rc = q_c.segment<2>(3 * c) + Rot(q_c[3 * c + 2]) * LocalPoint(model, c, jp);
    phi.segment<2>(2 * (c - 1)) = rp - rc;
  }
  return phi;
}

Eigen::MatrixXd JointConstraintJacobian(const Model& model, const Eigen::VectorXd& q_c) {
  SAGITTA_CHECK(q_c.size() == model.num_cartesian_coordinates());
  Eigen::MatrixXd jac =
      Eigen::MatrixXd::Zero(model.num_joint_constraints(), model.num_cartesian_coordinates());
  for (int c = 1; c < model.num_segments(); ++c) {
    const SegmentInfo& child = model.segments()[c];
    const int p = child.parent;
    const ModelPoint jp = child.joint_point;
    const int row = 2 * (c - 1);
    jac.block<2, 2>(row, 3 * p) = Eigen::Matrix2d::Identity();
    jac.block<2, 1>(row, 3 * p + 2) = RotD(q_c[3 * p + 2]) * LocalPoint(model, p, jp);
    jac.block<2, 2>(row, 3 * c) = -Eigen::Matrix2d::Identity();
    jac.block<2, 1>(row, 3 * c + 2) = -RotD(q_c[3 * c + 2]) * LocalPoint(model, c, jp);
  }
  return jac;
}

Eigen::VectorXd CartesianFromPoints(const Model& model, const Eigen::Matrix2Xd& points) {
  SAGITTA_CHECK(points.cols() == model.num_points());
  Eigen::VectorXd q_c(model.num_cartesian_coordinates());
  for (int s = 0; s < model.num_segments(); ++s) {
    const Axis axis = SegmentAxis(model.segments()[s].id);
    const Eigen::Vector2d a = points.col(IndexOf(axis.from));
    const Eigen::Vector2d b = points.col(IndexOf(axis.to));
    q_c.segment<2>(3 * s) = 0.5 * (a + b);
    q_c[3 * s + 2] = std::atan2(b.y() - a.y(), b.x() - a.x());
  }
  return q_c;
}

Eigen::Matrix2Xd PointsFromCartesian(const Model& model, const Eigen::VectorXd& q_c) {
  SAGITTA_CHECK(q_c.size() == model.num_cartesian_coordinates());
  Eigen::Matrix2Xd pts = Eigen::Matrix2Xd::Constant(2, model.num_points(), kNaN);
  std::vector<bool> done(model.num_points(), false);
  for (int s = 0; s < model.num_segments(); ++s) {
    for (ModelPoint p : model.segments()[s].points) {
      if (done[IndexOf(p)]) continue;
      pts.col(IndexOf(p)) = q_c.segment<2>(3 * s) + Rot(q_c[3 * s + 2]) * LocalPoint(model, s, p);
      done[IndexOf(p)] = true;
    }
  }
  return pts;
}

int ProjectFrame(const Model& model, const ProjectionOptions& options, Eigen::VectorXd* q_c,
                 double* constraint_norm) {
  int it = 0;
  Eigen::VectorXd phi = JointConstraints(model, *q_c);
  while (it < options.max_iterations && phi.cwiseAbs().maxCoeff() > options.tolerance_m) {
    const Eigen::MatrixXd jac = JointConstraintJacobian(model, *q_c);
    // Minimum-norm Newton step of the under-determined system Phi_q dq = -Phi.
    const Eigen::VectorXd lambda = (jac * jac.transpose()).ldlt().solve(phi);
    *q_c -= jac.transpose() * lambda;
    phi = JointConstraints(model, *q_c);
    ++it;
  }
  *constraint_norm = phi.cwiseAbs().maxCoeff();
  return it;
}

ProjectionResult ProjectConstantLengths(const Model& model, const LandmarkTable& near,
                                        const LandmarkTable* far_leg,
                                        const ProjectionOptions& options) {
  options.Check();
  if (far_leg != nullptr && far_leg->rows() == 0) far_leg = nullptr;
  if (model.has_far_leg() != (far_leg != nullptr)) {
    throw InputError(model.has_far_leg()
                         ? "projection: the model has the far leg but no far-leg landmarks given"
                         : "projection: far-leg landmarks given to a model without the far leg");
  }
  // Same input checks as the fit (unit, landmarks present, matching rows); discards the value.
  (void)MedianGeometry(near, far_leg);
  const std::size_t n = near.rows();
  const int np = model.num_points();
  static constexpr std::array<Landmark, 4> kFar = {Landmark::kCondyle, Landmark::kMalleolus,
                                                   Landmark::kHeel, Landmark::kMetatarsal};
  ProjectionResult r;
  r.frame = near.frame;
  r.time_s = near.time_s;
  r.landmarks = EmptyLandmarkTableLike(near, "m");
  for (int k = 0; k < kNumLandmarks; ++k) {
    r.landmarks.x[k].assign(n, kNaN);
    r.landmarks.y[k].assign(n, kNaN);
  }
  if (far_leg != nullptr) {
    r.far_landmarks = EmptyLandmarkTableLike(near, "m");
    for (Landmark l : kFar) {
      r.far_landmarks.x[LandmarkIndex(l)].assign(n, kNaN);
      r.far_landmarks.y[LandmarkIndex(l)].assign(n, kNaN);
    }
  }
  r.q_cartesian = Eigen::MatrixXd::Constant(model.num_cartesian_coordinates(),
                                            static_cast<Eigen::Index>(n), kNaN);
  r.iterations.assign(n, 0);
  r.constraint_norm.assign(n, kNaN);
  r.converged.assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix2Xd pts(2, np);
    for (int k = 0; k < kNumLandmarks; ++k) pts.col(k) << near.x[k][i], near.y[k][i];
    for (int j = 0; j < np - kNumLandmarks; ++j) {
      const int l = LandmarkIndex(kFar[j]);
      pts.col(kNumLandmarks + j) << far_leg->x[l][i], far_leg->y[l][i];
    }
    if (!pts.allFinite()) continue;
    Eigen::VectorXd q_c = CartesianFromPoints(model, pts);
    r.iterations[i] = ProjectFrame(model, options, &q_c, &r.constraint_norm[i]);
    r.converged[i] = r.constraint_norm[i] <= options.tolerance_m;
    r.q_cartesian.col(static_cast<Eigen::Index>(i)) = q_c;
    const Eigen::Matrix2Xd out = PointsFromCartesian(model, q_c);
    for (int k = 0; k < kNumLandmarks; ++k) {
      r.landmarks.x[k][i] = out(0, k);
      r.landmarks.y[k][i] = out(1, k);
    }
    for (int j = 0; j < np - kNumLandmarks; ++j) {
      const int l = LandmarkIndex(kFar[j]);
      r.far_landmarks.x[l][i] = out(0, kNumLandmarks + j);
      r.far_landmarks.y[l][i] = out(1, kNumLandmarks + j);
    }
  }
  return r;
}

}  // namespace sagitta
