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

constexpr double kMass = 56.7;

ChainInput WinterA3Chain() {
  const TimeSeries a2 = ReadWinter("winter_A2_filtered_marker_kinematics.flat.csv");
  const TimeSeries a3 = ReadWinter("winter_A3_segment_linear_angular_kinematics.flat.csv");
  const TimeSeries a5 = ReadWinter("winter_A5_reaction_forces_moments_grf.flat.csv");
  ChainInput in;
  in.time_s = a3.time_s();
  const std::size_t n = in.time_s.size();
  struct Def {
    const char* name;
    const char* a3;
    double frac, inertia;
    const char* proximal;  // A.2 marker of the proximal joint
  };
  // Masses 0.014/0.047/0.100 × 56.7 kg and the inertias that close Winter's moment balances
  // (testdata/winter/README_upstream.txt).
  const Def defs[] = {{"foot", "foot", 0.014, 0.00279, "ankle_lat_malleolus"},
                      {"leg", "leg", 0.047, 0.0350, "knee_lat_femoral_epicondyle"},
                      {"thigh", "thigh", 0.100, 0.0535, "hip_greater_trochanter"}};
  for (const Def& d : defs) {
    SegmentTrack s;
    s.name = d.name;
    s.mass_kg = d.frac * kMass;
    s.inertia_kgm2 = d.inertia;
    const std::string p = d.a3;
    for (std::size_t i = 0; i < n; ++i) {
      SegmentState f;
      f.com = {a3.Column(p + "_com_x_m")[i], a3.Column(p + "_com_y_m")[i]};
      f.com_acc = {a3.Column(p + "_com_ax_mps2")[i], a3.Column(p + "_com_ay_mps2")[i]};
      f.angle = a3.Column(p + "_theta_deg")[i] * M_PI / 180.0;
      f.omega = a3.Column(p + "_omega_radps")[i];
      f.alpha = a3.Column(p + "_alpha_radps2")[i];
      const std::string m = d.proximal;
      f.proximal = {a2.Column(m + "_x_m")[i], a2.Column(m + "_y_m")[i]};
      f.distal = f.com;  // not used by the foot-up recursion
      s.frames.push_back(f);
    }
    in.segments.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < n; ++i) {
    GroundLoad g;
    g.force = {a5.Column("foot_ground_Rx_N")[i], a5.Column("foot_ground_Ry_N")[i]};
    g.cop = {a5.Column("foot_ground_copx_m")[i], 0.0};
    g.contact = g.force.norm() > 0.0;
    g.moment_origin = Cross(g.cop, g.force);
    in.foot_load.push_back(g);
  }
  return in;
}

TEST(NewtonEuler, ReproducesWinterTableA5FromTableA3) {
  const ChainInput in = WinterA3Chain();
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
