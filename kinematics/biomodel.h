// The method paper's planar biomodel (Meireles, Silva & Flores 2007, Fig. 3 and Table 1): 7 rigid
// segments -- ½HAT, near thigh, leg, foot and far thigh, leg, foot -- joined by 6 revolute joints:
// hip x2 at the trochanter, knee x2 at the condyle, ankle x2 at the malleolus. In the paper's
// Cartesian coordinates that is 7 x 3 = 21 coordinates and 6 x 2 = 12 joint constraints: 9 DOF.
// When only the near leg is tracked the model is ½HAT + one leg (4 segments, 12 coordinates,
// 6 constraints, 6 DOF), as in the paper's dynamic analysis (its bodies 1 to 4).
//
// Frame: the walking frame of docs/conventions.md (x walking direction, y up, metres). Angles are
// radians counter-clockwise from +x, with the segment axes of docs/conventions.md:
//   hat   along trochanter -> shoulder        thigh along condyle -> trochanter
//   leg   along malleolus  -> condyle         foot  along heel    -> metatarsal
//
// Pinocchio-style split: `Model` is immutable (topology, which landmarks lie on each segment, and
// the segment constants = lengths and foot shape); the per-frame state is a configuration vector
// q (dim Model::nq()) of *minimal* coordinates:
//   q = [x_hip, y_hip, th_hat, th_thigh, th_leg, th_foot, (th_far_thigh, th_far_leg, th_far_foot)]
// with (x_hip, y_hip) the hip joint centre (= trochanter landmark, the root) in metres and th_* the
// segment angles. The joint centres coincide with landmarks in this model: hip = trochanter,
// knee = condyle, ankle = malleolus (both hips share the trochanter point of the ½HAT).
//
// The foot is a rigid triangle malleolus-heel-metatarsal. Its shape is three constants: the
// distances malleolus->heel (a) and malleolus->metatarsal (b) and the signed angle gamma from the
// vector malleolus->heel to the vector malleolus->metatarsal (counter-clockwise positive; about
// +90..+130 deg for a foot seen walking toward +x). The foot angle th_foot (heel -> metatarsal)
// then places heel = ankle + a u(th_foot - beta), metatarsal = ankle + b u(th_foot - beta + gamma),
// where u(t) = (cos t, sin t) and beta = atan2(b sin gamma, b cos gamma - a) is the direction of
// heel -> metatarsal in the frame where malleolus -> heel lies along +x.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/landmarks.h"

namespace sagitta {

// Segments, in the paper's Table 1 order (near = the paper's right side, far = left).
enum class Segment : int {
  kHat = 0,
  kThigh = 1,
  kLeg = 2,
  kFoot = 3,
  kFarThigh = 4,
  kFarLeg = 5,
  kFarFoot = 6,
};
inline constexpr int kMaxSegments = 7;
// Segment names as used in files: hat, thigh, leg, foot, far_thigh, far_leg, far_foot.
std::string_view SegmentName(Segment s);

// Points of the model: the six near-side landmarks of core/landmarks.h (same indices 0..5), then
// the far leg's condyle, malleolus, heel, metatarsal. The far leg shares the trochanter.
enum class ModelPoint : int {
  kShoulder = 0,
  kTrochanter = 1,
  kCondyle = 2,
  kMalleolus = 3,
  kHeel = 4,
  kMetatarsal = 5,
  kFarCondyle = 6,
  kFarMalleolus = 7,
  kFarHeel = 8,
  kFarMetatarsal = 9,
};
inline constexpr int kMaxModelPoints = 10;
// shoulder .. metatarsal, far_condyle, far_malleolus, far_heel, far_metatarsal.
std::string_view ModelPointName(ModelPoint p);

// Constants of one leg, metres and radians.
struct LegGeometry {
  double thigh_m = 0.0;       // trochanter -> condyle
  double leg_m = 0.0;         // condyle -> malleolus
  double heel_m = 0.0;        // foot triangle: malleolus -> heel (a)
  double metatarsal_m = 0.0;  // foot triangle: malleolus -> metatarsal (b)
  double foot_angle_rad = 0.0;  // foot triangle: signed angle heel-malleolus-metatarsal (gamma)

  // Heel -> metatarsal distance implied by the triangle (the foot segment's length), metres.
  double FootLength() const;
};

// Segment constants of the whole model. Parameter-block layouts used by the fit (contiguous, so
// the arrays' data() are Ceres parameter blocks):
//   near block (kNearParams = 6): [hat_m, thigh_m, leg_m, heel_m, metatarsal_m, foot_angle_rad]
//   far block  (kFarParams  = 5): [thigh_m, leg_m, heel_m, metatarsal_m, foot_angle_rad]
struct Geometry {
  double hat_m = 0.0;  // trochanter -> shoulder
  LegGeometry near;
  LegGeometry far;  // used only when the model has the far leg

  static constexpr int kNearParams = 6;
  static constexpr int kFarParams = 5;
  std::array<double, kNearParams> NearParams() const;
  std::array<double, kFarParams> FarParams() const;
  static Geometry FromParams(const double* near_params, const double* far_params /*nullable*/);
};

struct SegmentInfo {
  Segment id;
  int parent;  // index into Model::segments(), -1 for the root (½HAT)
  std::string joint;  // name of the joint to the parent: "hip", "knee", "ankle", "far_hip", ...
  ModelPoint joint_point;  // where that joint is (the root's is the hip/trochanter)
  std::vector<ModelPoint> points;  // model points fixed on this segment (joint points included)
};

class Model {
 public:
  // ½HAT + near leg (4 segments) or ½HAT + both legs (the paper's 7 segments).
  Model(bool with_far_leg, const Geometry& geometry);
  Model() : Model(false, Geometry{}) {}  // ½HAT + near leg, all constants 0

  bool has_far_leg() const { return with_far_leg_; }
  const Geometry& geometry() const { return geometry_; }
  // Same topology with other segment constants.
  Model WithGeometry(const Geometry& geometry) const { return Model(with_far_leg_, geometry); }

  const std::vector<SegmentInfo>& segments() const { return segments_; }
  int num_segments() const { return static_cast<int>(segments_.size()); }  // 4 or 7
  int num_joints() const { return num_segments() - 1; }                    // 3 or 6
  int num_points() const { return with_far_leg_ ? kMaxModelPoints : 6; }   // 6 or 10
  // Dimension of q (minimal coordinates = DOF): 2 + num_segments() = 6 or 9.
  int nq() const { return 2 + num_segments(); }
  // The paper's Cartesian description: 3 per segment (21 or 12) and 2 per revolute joint (12 or 6).
  int num_cartesian_coordinates() const { return 3 * num_segments(); }
  int num_joint_constraints() const { return 2 * num_joints(); }
  // One line for reports, e.g. "½HAT + near leg: 4 segments, 3 revolute joints, 12 Cartesian
  // coordinates, 6 DOF (far leg not tracked)".
  std::string Describe() const;

  // Index of q holding the angle of segment s (2 + segment index); checked.
  int AngleIndex(Segment s) const;

 private:
  bool with_far_leg_;
  Geometry geometry_;
  std::vector<SegmentInfo> segments_;
};

// Geometry of the paper's Table 1 (lengths; the foot triangle from its 0.1221 m foot length with
// a malleolus 0.05 m above the heel-metatarsal line, an assumption of ours: Table 1 gives no
// triangle). Useful as a nominal model, never as a fitted one.
Geometry PaperTable1Geometry();

// ---------------------------------------------------------------------------------------------
// Forward kinematics, templated so that Ceres' autodiff can differentiate it.
// One leg from the hip: leg = LegGeometry's 5 constants [thigh, leg, heel, metatarsal,
// foot_angle]; out = x, y of condyle, malleolus, heel, metatarsal (8 values), metres.
template <typename T>
void LegForwardKinematicsT(const T* leg, const T& x_hip, const T& y_hip, const T& th_thigh,
                           const T& th_leg, const T& th_foot, T* out) {
  using std::atan2;
  using std::cos;
  using std::sin;
  // The thigh axis points condyle -> trochanter, so the condyle lies at hip - L_thigh
  // u(th_thigh); likewise the malleolus at knee - L_leg u(th_leg).
  out[0] = x_hip - leg[0] * cos(th_thigh);
  out[1] = y_hip - leg[0] * sin(th_thigh);
  out[2] = out[0] - leg[1] * cos(th_leg);
  out[3] = out[1] - leg[1] * sin(th_leg);
  const T& a = leg[2];
  const T& b = leg[3];
  const T& gamma = leg[4];
  const T beta = atan2(b * sin(gamma), b * cos(gamma) - a);
  const T th_heel = th_foot - beta;
  const T th_met = th_heel + gamma;
  out[4] = out[2] + a * cos(th_heel);
  out[5] = out[3] + a * sin(th_heel);
  out[6] = out[2] + b * cos(th_met);
  out[7] = out[3] + b * sin(th_met);
}

// The whole model.
//   near: Geometry::kNearParams values, far: kFarParams values (ignored unless with_far).
//   q: nq values as above. points: out, 2 * num_points values (x, y per ModelPoint), metres.
template <typename T>
void ForwardKinematicsT(const T* near, const T* far, const T* q, bool with_far, T* points) {
  using std::cos;
  using std::sin;
  // ½HAT: trochanter = hip, shoulder = hip + L_hat u(th_hat).
  points[0] = q[0] + near[0] * cos(q[2]);
  points[1] = q[1] + near[0] * sin(q[2]);
  points[2] = q[0];
  points[3] = q[1];
  LegForwardKinematicsT(near + 1, q[0], q[1], q[3], q[4], q[5], points + 4);
  if (with_far) LegForwardKinematicsT(far, q[0], q[1], q[6], q[7], q[8], points + 12);
}

// Model points of configuration q (dim model.nq()), one column per ModelPoint (2 x num_points), m.
Eigen::Matrix2Xd ForwardKinematics(const Model& model, const Eigen::VectorXd& q);

// Joint angles (docs/conventions.md), radians: hip flexion = thigh - hat, knee flexion =
// thigh - leg, ankle dorsiflexion = foot - leg + pi/2.
struct JointAngles {
  double hip_flexion = 0.0;
  double knee_flexion = 0.0;
  double ankle_dorsiflexion = 0.0;
};
// Joint angles of q's near (far = false) or far leg.
JointAngles JointAnglesFromQ(const Model& model, const Eigen::VectorXd& q, bool far = false);
// The configuration with the given root position (m), ½HAT angle (rad) and joint angles per leg
// (the far leg's only when the model has it): the inverse of JointAnglesFromQ.
Eigen::VectorXd QFromJointAngles(const Model& model, double x_hip, double y_hip, double th_hat,
                                 const JointAngles& near, const JointAngles& far = {});

}  // namespace sagitta
