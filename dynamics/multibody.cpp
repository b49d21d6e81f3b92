#include "dynamics/multibody.h"

#include <Eigen/LU>

#include "core/error.h"

namespace sagitta::dynamics {
namespace {

Vec2 Perp(const Vec2& s) { return Vec2(-s.y(), s.x()); }

}  // namespace

MultibodySystem AssembleMultibody(const ChainInput& in, std::size_t i) {
  const int nb = static_cast<int>(in.segments.size());
  const int nj = nb - 1;  // revolute joints between bodies
  const int n = 3 * nb;
  const int m = 2 * nj + nj + 3;
  MultibodySystem sys;
  sys.mass = Eigen::MatrixXd::Zero(n, n);
  sys.jacobian = Eigen::MatrixXd::Zero(m, n);
  sys.gamma = Eigen::VectorXd::Zero(m);
  sys.force = Eigen::VectorXd::Zero(n);
  for (int b = 0; b < nb; ++b) {
    const SegmentTrack& seg = in.segments[b];
    sys.mass(3 * b, 3 * b) = seg.mass_kg;
    sys.mass(3 * b + 1, 3 * b + 1) = seg.mass_kg;
    sys.mass(3 * b + 2, 3 * b + 2) = seg.inertia_kgm2;
    sys.force(3 * b + 1) = -seg.mass_kg * in.gravity;
  }
  // Ground load on the foot (body 0): force at the CM plus its moment about the CM.
  const GroundLoad& gl = in.foot_load[i];
  const Vec2 c0 = in.segments[0].frames[i].com;
  sys.force.segment<2>(0) += gl.force;
  sys.force(2) += gl.moment_origin - Cross(c0, gl.force);

  int row = 0;
  for (int j = 0; j < nj; ++j) {  // revolute joint at segment j's proximal point
    const SegmentState& a = in.segments[j].frames[i];
    const SegmentState& b = in.segments[j + 1].frames[i];
    const Vec2 sa = a.proximal - a.com;
    const Vec2 sb = a.proximal - b.com;
    sys.jacobian.block<2, 2>(row, 3 * j).setIdentity();
    sys.jacobian.block<2, 1>(row, 3 * j + 2) = Perp(sa);
    sys.jacobian.block<2, 2>(row, 3 * (j + 1)) = -Eigen::Matrix2d::Identity();
    sys.jacobian.block<2, 1>(row, 3 * (j + 1) + 2) = -Perp(sb);
    sys.gamma.segment<2>(row) = sa * a.omega * a.omega - sb * b.omega * b.omega;
    row += 2;
  }
  for (int j = 0; j < nj; ++j) {  // relative-angle guides
    sys.jacobian(row, 3 * j + 2) = 1.0;
    sys.jacobian(row, 3 * (j + 1) + 2) = -1.0;
    sys.gamma(row) = in.segments[j].frames[i].alpha - in.segments[j + 1].frames[i].alpha;
    ++row;
  }
  const SegmentState& r = in.segments[nb - 1].frames[i];  // root guides
  for (int k = 0; k < 3; ++k) sys.jacobian(row + k, 3 * (nb - 1) + k) = 1.0;
  sys.gamma.segment<2>(row) = r.com_acc;
  sys.gamma(row + 2) = r.alpha;
  return sys;
}

MultibodySolution MultibodyInverseDynamics(const ChainInput& in) {
  ValidateChain(in);
  const std::size_t nf = in.time_s.size();
  const int nb = static_cast<int>(in.segments.size());
  const int nj = nb - 1;
  const bool has_hat = in.segments.back().name == "hat";
  const int njoints_out = has_hat ? nj : nb;
  MultibodySolution sol;
  sol.loads.joints.assign(njoints_out, std::vector<JointLoad>(nf));
  if (has_hat) sol.loads.hat_residual.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    const MultibodySystem sys = AssembleMultibody(in, i);
    const int n = static_cast<int>(sys.mass.rows());
    const int m = static_cast<int>(sys.jacobian.rows());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
    kkt.topLeftCorner(n, n) = sys.mass;
    kkt.topRightCorner(n, m) = sys.jacobian.transpose();
    kkt.bottomLeftCorner(m, n) = sys.jacobian;
    Eigen::VectorXd rhs(n + m);
    rhs << sys.force, sys.gamma;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(kkt);
    const Eigen::VectorXd x = lu.solve(rhs);
    SAGITTA_CHECK(x.allFinite(), "singular multibody system at frame ", i);
    sol.accelerations.push_back(x.head(n));
    const Eigen::VectorXd lambda = x.tail(m);
    for (int j = 0; j < nj; ++j) {
      sol.loads.joints[j][i].force = -lambda.segment<2>(2 * j);
      sol.loads.joints[j][i].moment = -lambda(2 * nj + j);
    }
    // Root guides: the load at the root's CM that makes it follow the measured motion.
    const Vec2 f_root = -lambda.segment<2>(3 * nj);
    const double m_root = -lambda(3 * nj + 2);
    if (has_hat) {
      sol.loads.hat_residual[i] = JointLoad{f_root, m_root};
    } else {
      // Without a hat the root is the most distal missing link's child: its guide load is the
      // load at its proximal joint, moved from the CM to the joint.
      const SegmentState& r = in.segments[nb - 1].frames[i];
      sol.loads.joints[nb - 1][i] = JointLoad{f_root, m_root - Cross(r.proximal - r.com, f_root)};
    }
  }
  return sol;
}

}  // namespace sagitta::dynamics
