// Newton–Euler foot-up on Winter's OWN segment kinematics (Table A.3) and force-plate data
// (Table A.5 GRF/COP), joint positions from Table A.2: this isolates the dynamics from the
// kinematics, so Winter's joint forces and moments (Table A.5) must be reproduced to about the
// rounding of the printed tables.
#include "dynamics/newton_euler.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "dynamics/winter_testdata.h"

namespace sagitta::dynamics {
namespace {

using testdata::Compare;
using testdata::ReadWinter;
using testdata::WinterA3Chain;

TEST(NewtonEuler, ReproducesWinterTableA5FromTableA3) {
  const ChainInput in = WinterA3Chain(/*with_hat=*/false);
  const ChainLoads loads = NewtonEulerFootUp(in);
  const TimeSeries a5 = ReadWinter("winter_A5_reaction_forces_moments_grf.flat.csv");
  const char* cols[3][3] = {{"foot_ankle_Rx_N", "foot_ankle_Ry_N", "foot_ankle_moment_Nm"},
                            {"leg_knee_Rx_N", "leg_knee_Ry_N", "leg_knee_moment_Nm"},
                            {"thigh_hip_Rx_N", "thigh_hip_Ry_N", "thigh_hip_moment_Nm"}};
  ASSERT_EQ(loads.joints.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    for (int c = 0; c < 3; ++c) {
      std::vector<double> got;
      for (const JointLoad& l : loads.joints[j]) got.push_back(c < 2 ? l.force[c] : l.moment);
      const auto a = Compare(got, a5.Column(cols[j][c]));
      std::printf("  A.3->A.5 %-22s r = %.5f  RMS = %.3f (%.2f%% of peak %.1f)\n", cols[j][c], a.r,
                  a.rms, 100 * a.rms_frac(), a.peak);
      // Tables printed to 0.1 N / 0.1 N·m and kinematics to 2-3 digits: agreement to within 1% of
      // the peak means the recursion and sign conventions are Winter's.
      EXPECT_GT(a.r, 0.9995) << cols[j][c];
      EXPECT_LT(a.rms_frac(), 0.01) << cols[j][c];
    }
  }
}

TEST(NewtonEuler, StaticChainCarriesTheGroundForce) {
  // A standing chain (no motion): every joint force is the ground force minus the weight below;
  // the ankle moment balances the ground force's moment about the ankle and the foot's weight.
  ChainInput in;
  in.time_s = {0.0};
  const double masses[] = {1.0, 3.0, 7.0};
  const Vec2 joints[] = {{0.1, 0.08}, {0.12, 0.5}, {0.1, 0.9}};  // ankle, knee, hip
  for (int k = 0; k < 3; ++k) {
    SegmentTrack s;
    s.name = k == 0 ? "foot" : (k == 1 ? "leg" : "thigh");
    s.mass_kg = masses[k];
    s.inertia_kgm2 = 0.1;
    SegmentState f;
    f.proximal = joints[k];
    f.distal = k == 0 ? Vec2(0.25, 0.0) : joints[k - 1];
    f.com = 0.5 * (f.proximal + f.distal);
    s.frames = {f};
    in.segments.push_back(s);
  }
  GroundLoad g;
  g.force = {0.0, 500.0};
  g.cop = {0.2, 0.0};
  g.moment_origin = Cross(g.cop, g.force);
  g.contact = true;
  in.foot_load = {g};
  const ChainLoads l = NewtonEulerFootUp(in);
  EXPECT_NEAR(l.joints[0][0].force.y(), -(500.0 - 1.0 * 9.81), 1e-9);
  EXPECT_NEAR(l.joints[1][0].force.y(), -(500.0 - 4.0 * 9.81), 1e-9);
  EXPECT_NEAR(l.joints[2][0].force.y(), -(500.0 - 11.0 * 9.81), 1e-9);
  // Ankle: the GRF's lever arm about the ankle is 0.1 m in front: a plantarflexor (negative) load.
  const double foot_cm_x = 0.5 * (0.1 + 0.25);
  EXPECT_NEAR(l.joints[0][0].moment, -(500.0 * 0.1 - 1.0 * 9.81 * (foot_cm_x - 0.1)), 1e-9);
}

}  // namespace
}  // namespace sagitta::dynamics
