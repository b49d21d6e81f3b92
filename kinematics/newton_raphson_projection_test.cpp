#include "kinematics/newton_raphson_projection.h"

#include <cmath>
#include <numbers>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "kinematics/consistent_fit.h"
#include "kinematics/synthetic_gait_testing.h"

namespace sagitta {
namespace {

using testing::MakeSyntheticGait;
using testing::SyntheticGaitOptions;

// Phi(q_c) with the analytic Phi_q as a Ceres cost function, so GradientChecker can compare the
// hand-written Jacobian with numeric differentiation.
class ConstraintCost : public ceres::CostFunction {
 public:
  explicit ConstraintCost(const Model& m) : model_(m) {
    set_num_residuals(m.num_joint_constraints());
    mutable_parameter_block_sizes()->push_back(m.num_cartesian_coordinates());
  }
  bool Evaluate(double const* const* params, double* residuals,
                double** jacobians) const override {
    const int n = model_.num_cartesian_coordinates();
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(params[0], n);
    Eigen::Map<Eigen::VectorXd>(residuals, model_.num_joint_constraints()) =
        JointConstraints(model_, q);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], model_.num_joint_constraints(), n) = JointConstraintJacobian(model_, q);
    }
    return true;
  }

 private:
  Model model_;
};

TEST(NewtonRaphsonProjection, AnalyticJacobianPassesGradientChecker) {
  for (bool far : {false, true}) {
    const auto s = MakeSyntheticGait(PaperTable1Geometry(), far, SyntheticGaitOptions{});
    const Model& model = s.truth;
    Eigen::Matrix2Xd pts(2, model.num_points());
    for (int k = 0; k < kNumLandmarks; ++k) pts.col(k) << s.noisy_near.x[k][17], s.noisy_near.y[k][17];
    for (int j = 0; j + kNumLandmarks < model.num_points(); ++j) {
      pts.col(kNumLandmarks + j) << s.noisy_far.x[2 + j][17], s.noisy_far.y[2 + j][17];
    }
    Eigen::VectorXd q = CartesianFromPoints(model, pts);
    ConstraintCost cost(model);
    ceres::NumericDiffOptions nd;
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(&cost, no_manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[] = {q.data()};
    EXPECT_TRUE(checker.Probe(params, 1e-7, &results)) << results.error_log;
    EXPECT_LT(results.maximum_relative_error, 1e-7);
  }
}

// The paper's claim: a convergent consistent configuration after 3 or 4 iterations. Bar: the joint
// constraints hold to 1e-10 m after <= 5 iterations on every frame of a noisy clip, and the
// projected landmarks have the fixed lengths.
TEST(NewtonRaphsonProjection, ConvergesToConstraintsInAtMostFiveIterations) {
  for (bool far : {false, true}) {
    const auto s = MakeSyntheticGait(PaperTable1Geometry(), far, SyntheticGaitOptions{});
    const LandmarkTable* far_tab = far ? &s.noisy_far : nullptr;
    const Model model = s.truth.WithGeometry(MedianGeometry(s.noisy_near, far_tab));
    ProjectionOptions o;
    o.tolerance_m = 1e-12;
    const ProjectionResult r = ProjectConstantLengths(model, s.noisy_near, far_tab, o);
    int max_it = 0;
    for (std::size_t i = 0; i < r.iterations.size(); ++i) {
      ASSERT_TRUE(r.converged[i]) << "frame " << i;
      max_it = std::max(max_it, r.iterations[i]);
      const Eigen::VectorXd phi =
          JointConstraints(model, r.q_cartesian.col(static_cast<Eigen::Index>(i)));
      EXPECT_LT(phi.cwiseAbs().maxCoeff(), 1e-10);
      const double thigh = std::hypot(r.landmarks.x[1][i] - r.landmarks.x[2][i],
                                      r.landmarks.y[1][i] - r.landmarks.y[2][i]);
      EXPECT_NEAR(thigh, model.geometry().near.thigh_m, 1e-9);
      const double leg = std::hypot(r.landmarks.x[2][i] - r.landmarks.x[3][i],
                                    r.landmarks.y[2][i] - r.landmarks.y[3][i]);
      EXPECT_NEAR(leg, model.geometry().near.leg_m, 1e-9);
      if (far) {
        const double far_leg = std::hypot(r.far_landmarks.x[2][i] - r.far_landmarks.x[3][i],
                                          r.far_landmarks.y[2][i] - r.far_landmarks.y[3][i]);
        EXPECT_NEAR(far_leg, model.geometry().far.leg_m, 1e-9);
      }
    }
    EXPECT_LE(max_it, 5);
    EXPECT_GE(max_it, 2);  // the noisy start really violates the joints
  }
}

TEST(NewtonRaphsonProjection, LocalPointsReproduceTheBiomodel) {
  // Cartesian coordinates computed from exact model points must satisfy the joints exactly and
  // give the points back: the body frames agree with biomodel.h's forward kinematics.
  const Model m(true, PaperTable1Geometry());
  Eigen::VectorXd q(9);
  q << 0.4, 0.9, 1.5, 1.9, 1.2, 0.2, 1.3, 1.6, -0.3;
  const Eigen::Matrix2Xd pts = ForwardKinematics(m, q);
  const Eigen::VectorXd qc = CartesianFromPoints(m, pts);
  EXPECT_LT(JointConstraints(m, qc).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((PointsFromCartesian(m, qc) - pts).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(NewtonRaphsonProjection, MissingMarkerFrameIsNotProjected) {
  auto s = MakeSyntheticGait(PaperTable1Geometry(), false, SyntheticGaitOptions{});
  s.noisy_near.x[LandmarkIndex(Landmark::kHeel)][10] = std::nan("");
  const Model model = s.truth;
  const ProjectionResult r = ProjectConstantLengths(model, s.noisy_near, nullptr, {});
  EXPECT_TRUE(std::isnan(r.landmarks.x[0][10]));
  EXPECT_FALSE(r.converged[10]);
  EXPECT_TRUE(r.converged[11]);
}

}  // namespace
}  // namespace sagitta
