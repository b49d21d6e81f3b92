#include "kinematics/biomodel.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector2d Pt(const Eigen::Matrix2Xd& pts, ModelPoint p) {
  return pts.col(static_cast<int>(p));
}
double Dist(const Eigen::Matrix2Xd& pts, ModelPoint a, ModelPoint b) {
  return (Pt(pts, a) - Pt(pts, b)).norm();
}
double LineAngle(const Eigen::Matrix2Xd& pts, ModelPoint from, ModelPoint to) {
  const Eigen::Vector2d d = Pt(pts, to) - Pt(pts, from);
  return std::atan2(d.y(), d.x());
}
double Wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

TEST(Biomodel, PaperCountsSevenSegments) {
  const Model m(true, PaperTable1Geometry());
  EXPECT_EQ(m.num_segments(), 7);
  EXPECT_EQ(m.num_joints(), 6);
  EXPECT_EQ(m.num_cartesian_coordinates(), 21);   // paper: n = 21
  EXPECT_EQ(m.num_joint_constraints(), 12);       // paper: 6 x 2 = 12
  EXPECT_EQ(m.nq(), 9);                           // paper: 9 DOF
  EXPECT_EQ(m.num_cartesian_coordinates() - m.num_joint_constraints(), m.nq());
  EXPECT_EQ(m.num_points(), 10);
}

TEST(Biomodel, NearLegOnlyIsHatPlusOneLegAndSaysSo) {
  const Model m(false, PaperTable1Geometry());
  EXPECT_EQ(m.num_segments(), 4);
  EXPECT_EQ(m.num_cartesian_coordinates() - m.num_joint_constraints(), 6);
  EXPECT_EQ(m.nq(), 6);
  EXPECT_NE(m.Describe().find("far leg not tracked"), std::string::npos) << m.Describe();
  EXPECT_THROW(m.AngleIndex(Segment::kFarLeg), std::logic_error);
}

TEST(Biomodel, ParentsAndJointsFollowTheChain) {
  const Model m(true, PaperTable1Geometry());
  const auto& s = m.segments();
  EXPECT_EQ(s[0].parent, -1);
  EXPECT_EQ(s[1].parent, 0);  // thigh on hat (hip)
  EXPECT_EQ(s[2].parent, 1);  // leg on thigh (knee)
  EXPECT_EQ(s[3].parent, 2);  // foot on leg (ankle)
  EXPECT_EQ(s[4].parent, 0);  // far thigh on hat (far hip)
  EXPECT_EQ(s[5].parent, 4);
  EXPECT_EQ(s[6].parent, 5);
  EXPECT_EQ(s[2].joint_point, ModelPoint::kCondyle);
  EXPECT_EQ(s[3].joint_point, ModelPoint::kMalleolus);
  EXPECT_EQ(s[3].points.size(), 3u);  // the foot triangle
}

// Forward kinematics against plane geometry: distances are the segment constants, the marker
// lines have the segment angles, the foot triangle has its angle, for random configurations.
TEST(Biomodel, ForwardKinematicsHasTheConstantsAndAngles) {
  Geometry g = PaperTable1Geometry();
  g.far = {0.33, 0.40, 0.065, 0.13, 100.0 * kDeg};
  const Model m(true, g);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(9);
    for (int j = 0; j < 9; ++j) q[j] = u(rng);
    const Eigen::Matrix2Xd p = ForwardKinematics(m, q);
    using P = ModelPoint;
    EXPECT_NEAR((Pt(p, P::kTrochanter) - q.head<2>()).norm(), 0.0, 1e-15);
    EXPECT_NEAR(Dist(p, P::kTrochanter, P::kShoulder), g.hat_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kTrochanter, P::kCondyle), g.near.thigh_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kCondyle, P::kMalleolus), g.near.leg_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kMalleolus, P::kHeel), g.near.heel_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kMalleolus, P::kMetatarsal), g.near.metatarsal_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kHeel, P::kMetatarsal), g.near.FootLength(), 1e-12);
    EXPECT_NEAR(Dist(p, P::kTrochanter, P::kFarCondyle), g.far.thigh_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kFarCondyle, P::kFarMalleolus), g.far.leg_m, 1e-12);
    EXPECT_NEAR(Dist(p, P::kFarMalleolus, P::kFarMetatarsal), g.far.metatarsal_m, 1e-12);
    EXPECT_NEAR(Wrap(LineAngle(p, P::kTrochanter, P::kShoulder) - q[2]), 0.0, 1e-12);
    EXPECT_NEAR(Wrap(LineAngle(p, P::kCondyle, P::kTrochanter) - q[3]), 0.0, 1e-12);
    EXPECT_NEAR(Wrap(LineAngle(p, P::kMalleolus, P::kCondyle) - q[4]), 0.0, 1e-12);
    EXPECT_NEAR(Wrap(LineAngle(p, P::kHeel, P::kMetatarsal) - q[5]), 0.0, 1e-12);
    EXPECT_NEAR(Wrap(LineAngle(p, P::kFarHeel, P::kFarMetatarsal) - q[8]), 0.0, 1e-12);
    const double gamma = Wrap(LineAngle(p, P::kMalleolus, P::kMetatarsal) -
                              LineAngle(p, P::kMalleolus, P::kHeel));
    EXPECT_NEAR(gamma, g.near.foot_angle_rad, 1e-12);
  }
}

// Standing upright: trunk, thigh and leg vertical, foot horizontal -> all joint angles 0; a
// 90 deg flexed hip points the thigh forward (+x) with the knee in front of the hip.
TEST(Biomodel, JointAngleDefinitionsOfConventions) {
  const Model m(false, PaperTable1Geometry());
  Eigen::VectorXd q(6);
  q << 0.0, 0.9, 90 * kDeg, 90 * kDeg, 90 * kDeg, 0.0;
  const JointAngles j = JointAnglesFromQ(m, q);
  EXPECT_NEAR(j.hip_flexion, 0.0, 1e-15);
  EXPECT_NEAR(j.knee_flexion, 0.0, 1e-15);
  EXPECT_NEAR(j.ankle_dorsiflexion, 0.0, 1e-15);
  const Eigen::Matrix2Xd up = ForwardKinematics(m, q);
  EXPECT_NEAR(Pt(up, ModelPoint::kCondyle).y(), 0.9 - 0.3141, 1e-12);  // knee below the hip
  EXPECT_NEAR(Pt(up, ModelPoint::kShoulder).y(), 0.9 + 0.2575, 1e-12);

  const Eigen::VectorXd flexed = QFromJointAngles(m, 0.0, 0.9, 90 * kDeg, {90 * kDeg, 0.0, 0.0});
  const Eigen::Matrix2Xd p = ForwardKinematics(m, flexed);
  // Thigh angle 180 deg: condyle -> trochanter points to -x, so the knee is at +x of the hip.
  EXPECT_NEAR(Pt(p, ModelPoint::kCondyle).x(), 0.3141, 1e-12);
  EXPECT_NEAR(Pt(p, ModelPoint::kCondyle).y(), 0.9, 1e-12);
}

TEST(Biomodel, JointAnglesRoundTrip) {
  const Model m(true, PaperTable1Geometry());
  const JointAngles near{25 * kDeg, 60 * kDeg, -12 * kDeg};
  const JointAngles far{-8 * kDeg, 5 * kDeg, 7 * kDeg};
  const Eigen::VectorXd q = QFromJointAngles(m, 1.0, 0.9, 87 * kDeg, near, far);
  const JointAngles n2 = JointAnglesFromQ(m, q, false);
  const JointAngles f2 = JointAnglesFromQ(m, q, true);
  EXPECT_NEAR(n2.hip_flexion, near.hip_flexion, 1e-15);
  EXPECT_NEAR(n2.knee_flexion, near.knee_flexion, 1e-15);
  EXPECT_NEAR(n2.ankle_dorsiflexion, near.ankle_dorsiflexion, 1e-15);
  EXPECT_NEAR(f2.hip_flexion, far.hip_flexion, 1e-15);
  EXPECT_NEAR(f2.knee_flexion, far.knee_flexion, 1e-15);
  EXPECT_NEAR(f2.ankle_dorsiflexion, far.ankle_dorsiflexion, 1e-15);
}

TEST(Biomodel, GeometryParamsRoundTrip) {
  Geometry g = PaperTable1Geometry();
  g.far.leg_m = 0.41;
  const auto n = g.NearParams();
  const auto f = g.FarParams();
  const Geometry h = Geometry::FromParams(n.data(), f.data());
  EXPECT_EQ(h.hat_m, g.hat_m);
  EXPECT_EQ(h.near.foot_angle_rad, g.near.foot_angle_rad);
  EXPECT_EQ(h.far.leg_m, 0.41);
}

}  // namespace
}  // namespace sagitta
