// The method paper's baseline for kinematic consistency (Meireles, Silva & Flores 2007, sec. 4):
// per frame, the paper's Cartesian coordinates q_c (3 per segment: x, y of the body's reference
// point and its angle phi) are first estimated from the raw markers and then projected onto the
// revolute-joint constraints Phi(q_c) = 0 with the segment lengths held fixed, by Newton-Raphson:
//   Phi_q(q_c) dq = -Phi(q_c),  q_c <- q_c + dq,
// an under-determined system (12 equations, 21 unknowns for the 7-segment model) solved for the
// minimum-norm step dq = -Phi_q^T (Phi_q Phi_q^T)^-1 Phi. The paper reports convergence in 3-4
// iterations.
//
// Body frames (walking frame, m, rad): each body's reference point is the mid-point of its axis
// (hat: trochanter-shoulder; thigh: condyle-trochanter; leg: malleolus-condyle; foot:
// heel-metatarsal) and phi is the segment angle of docs/conventions.md. The paper uses the CM; for
// a minimum-norm projection the choice of body point only changes the metric of the projection.
// q_c layout: [x, y, phi] per segment in Model::segments() order.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/landmark_table.h"
#include "kinematics/biomodel.h"

namespace sagitta {

struct ProjectionOptions {
  int max_iterations = 10;          // Newton-Raphson iterations per frame
  double tolerance_m = 1e-12;       // stop when max |Phi| (joint separation, m) is below this
  void Check() const;
};

struct ProjectionResult {
  std::vector<long long> frame;
  std::vector<double> time_s;
  // Projected landmarks (walking frame, m): the six near-side landmarks; NaN for frames where a
  // marker needed for the initial estimate is missing (the baseline does not bridge gaps).
  LandmarkTable landmarks;
  LandmarkTable far_landmarks;  // condyle, malleolus, heel, metatarsal; rows() == 0 without far leg
  Eigen::MatrixXd q_cartesian;  // 3 * num_segments x frames
  std::vector<int> iterations;          // per frame, Newton-Raphson iterations used
  std::vector<double> constraint_norm;  // per frame, final max |Phi| (m); NaN when not projected
  std::vector<bool> converged;          // per frame, max |Phi| <= tolerance_m
};

// Projects every frame onto the model's geometry (e.g. MedianGeometry of the same data).
// Tables as for FitConsistent (kinematics/consistent_fit.h); `far_leg` only for a model with the
// far leg. InputError for a wrong unit, missing landmark columns or mismatched tables.
ProjectionResult ProjectConstantLengths(const Model& model, const LandmarkTable& near,
                                        const LandmarkTable* far_leg,
                                        const ProjectionOptions& options);

// Building blocks (exposed for tests).
// Body-frame coordinates of a model point on segment `segment_index` (m).
Eigen::Vector2d LocalPoint(const Model& model, int segment_index, ModelPoint p);
// Phi(q_c): for each joint (segments 1.., in order) parent point - child point (2 per joint, m).
Eigen::VectorXd JointConstraints(const Model& model, const Eigen::VectorXd& q_c);
// Phi_q(q_c), analytic (2 * num_joints x 3 * num_segments).
Eigen::MatrixXd JointConstraintJacobian(const Model& model, const Eigen::VectorXd& q_c);
// Cartesian coordinates of each body from its own axis markers (points: 2 x num_points, m).
Eigen::VectorXd CartesianFromPoints(const Model& model, const Eigen::Matrix2Xd& points);
// Model points from q_c; a joint point is taken from the proximal body (segment holding it first).
Eigen::Matrix2Xd PointsFromCartesian(const Model& model, const Eigen::VectorXd& q_c);
// One frame's projection: returns the iterations used; q_c is updated in place.
int ProjectFrame(const Model& model, const ProjectionOptions& options, Eigen::VectorXd* q_c,
                 double* constraint_norm);

}  // namespace sagitta
