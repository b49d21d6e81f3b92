// The kinematics pipeline on synthetic motion with analytic kinematics (no noise): segment angles,
// angular velocities / accelerations and CM accelerations against the closed-form derivatives;
// walking-direction mirroring; missing segments; subject-file parameters; files round trip; bad
// input.
#include "kinematics/kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {

constexpr double kPi = std::numbers::pi;

// A planar chain: hip moving forward, four segments with sinusoidal angles (0.9 Hz stride and its
// 2nd harmonic). Angles of the axes of docs/conventions.md.
struct Motion {
  double fs = 100.0, seconds = 3.0;
  static constexpr double w = 2 * kPi * 0.9;
  // angle(t) = c + a1 sin(w t + p1) + a2 sin(2 w t + p2)
  struct Ang {
    double c, a1, p1, a2, p2;
    double v(double t) const { return c + a1 * std::sin(w * t + p1) + a2 * std::sin(2 * w * t + p2); }
    double d(double t) const { return a1 * w * std::cos(w * t + p1) + 2 * w * a2 * std::cos(2 * w * t + p2); }
    double dd(double t) const { return -a1 * w * w * std::sin(w * t + p1) - 4 * w * w * a2 * std::sin(2 * w * t + p2); }
  };
  Ang hat{1.50, 0.03, 0.2, 0.01, 0.0}, thigh{1.57, 0.35, 0.0, 0.05, 1.0}, leg{1.30, 0.45, -0.8, 0.10, 0.3},
      foot{0.10, 0.30, -1.2, 0.08, 0.5};
  double l_hat = 0.5, l_thigh = 0.42, l_leg = 0.41, heel_back = 0.05, heel_down = 0.06, foot_len = 0.20;

  // Positions of every landmark and analytic second derivatives, by forward kinematics.
  struct P {
    Eigen::Vector2d p, a;
  };
  std::map<std::string, P> At(double t) const {
    auto u = [](double th) -> Eigen::Vector2d { return Eigen::Vector2d(std::cos(th), std::sin(th)); };
    auto up = [](double th) -> Eigen::Vector2d { return Eigen::Vector2d(-std::sin(th), std::cos(th)); };
    // Second derivative of L u(theta): L (theta'' up - theta'^2 u).
    auto acc = [&](const Ang& g, double L) -> Eigen::Vector2d { return L * (g.dd(t) * up(g.v(t)) - g.d(t) * g.d(t) * u(g.v(t))); };
    std::map<std::string, P> m;
    const double wh = 2 * kPi * 1.8;
    const Eigen::Vector2d hip(0.3 + 1.2 * t + 0.02 * std::sin(w * t), 0.90 + 0.01 * std::sin(wh * t));
    const Eigen::Vector2d hip_a(-0.02 * w * w * std::sin(w * t), -0.01 * wh * wh * std::sin(wh * t));
    m["trochanter"] = {hip, hip_a};
    m["shoulder"] = {hip + l_hat * u(hat.v(t)), hip_a + acc(hat, l_hat)};
    m["condyle"] = {hip - l_thigh * u(thigh.v(t)), hip_a - acc(thigh, l_thigh)};
    const P& k = m["condyle"];
    m["malleolus"] = {k.p - l_leg * u(leg.v(t)), k.a - acc(leg, l_leg)};
    const P& a = m["malleolus"];
    // Heel: a fixed point of the foot; metatarsal = heel + foot_len u(foot angle).
    const double th = foot.v(t);
    const Eigen::Vector2d off = -heel_back * u(th) - heel_down * up(th);
    const Eigen::Vector2d off_a = -heel_back * (foot.dd(t) * up(th) - foot.d(t) * foot.d(t) * u(th)) -
                                  heel_down * (-foot.dd(t) * u(th) - foot.d(t) * foot.d(t) * up(th));
    m["heel"] = {a.p + off, a.a + off_a};
    m["metatarsal"] = {m["heel"].p + foot_len * u(th), m["heel"].a + acc(foot, foot_len)};
    return m;
  }

  LandmarkTable Table(bool mirror = false) const {
    LandmarkTable t;
    t.unit = "m";
    const int n = static_cast<int>(seconds * fs) + 1;
    for (int i = 0; i < n; ++i) {
      t.frame.push_back(i);
      t.time_s.push_back(i / fs);
      const auto m = At(i / fs);
      for (Landmark l : kAllLandmarks) {
        const P& p = m.at(std::string(LandmarkName(l)));
        t.x[LandmarkIndex(l)].push_back(mirror ? -p.p.x() : p.p.x());
        t.y[LandmarkIndex(l)].push_back(p.p.y());
      }
    }
    return t;
  }
};

Subject Mass(double kg) {
  Subject s;
  s.mass_kg = kg;
  return s;
}

KinematicsOptions Opt() {
  KinematicsOptions o;
  o.cutoff_hz = 10.0;  // the motion has nothing above 1.8 Hz
  o.consistent_fit = false;
  return o;
}

TEST(Kinematics, AnalyticSegmentAndCentreOfMassKinematics) {
  const Motion mo;
  const KinematicsResult r = ComputeKinematics(mo.Table(), Mass(70.0), Opt());
  ASSERT_EQ(r.walking_direction, "left_to_right");
  ASSERT_TRUE(r.missing.empty());
  const std::map<std::string, const Motion::Ang*> ang = {
      {"hat", &mo.hat}, {"thigh", &mo.thigh}, {"leg", &mo.leg}, {"foot", &mo.foot}};
  const std::size_t n = r.time_s.size();
  for (const auto& [name, g] : ang) {
    const SegmentKinematics& k = r.segments.at(name);
    double e_th = 0, e_w = 0, e_a = 0, amp_w = 0, amp_a = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = r.time_s[i];
      e_th = std::max(e_th, std::abs(k.angle_rad[i] - g->v(t)));
      e_w = std::max(e_w, std::abs(k.omega_radps[i] - g->d(t)));
      e_a = std::max(e_a, std::abs(k.alpha_radps2[i] - g->dd(t)));
      amp_w = std::max(amp_w, std::abs(g->d(t)));
      amp_a = std::max(amp_a, std::abs(g->dd(t)));
    }
    // Every frame, ends included.
    EXPECT_LT(e_th * 180 / kPi, 0.05) << name;
    EXPECT_LT(e_w / amp_w, 0.01) << name;
    EXPECT_LT(e_a / amp_a, 0.03) << name;
  }
  // CM accelerations: thigh CM at 0.433 of trochanter -> condyle (Winter's table).
  const SegmentModel& th = r.model.at("thigh");
  EXPECT_NEAR(th.length_m, mo.l_thigh, 1e-6);
  EXPECT_NEAR(th.mass_kg, 7.0, 1e-12);
  EXPECT_NEAR(th.com_from_proximal_m, 0.433 * mo.l_thigh, 1e-6);
  EXPECT_NEAR(th.inertia_kgm2, 7.0 * std::pow(0.323 * mo.l_thigh, 2), 1e-6);
  EXPECT_EQ(th.source, "winter2009");
  double e = 0, amp = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto m = mo.At(r.time_s[i]);
    const Eigen::Vector2d a = m.at("trochanter").a + 0.433 * (m.at("condyle").a - m.at("trochanter").a);
    e = std::max(e, (r.segments.at("thigh").com_a_mps2[i] - a).norm());
    amp = std::max(amp, a.norm());
  }
  EXPECT_LT(e / amp, 0.03);
  // Joint angles, conventions.md.
  for (std::size_t i = 0; i < n; i += 37) {
    const double t = r.time_s[i];
    EXPECT_NEAR(r.joint_angles_rad.at("hip_flexion")[i], mo.thigh.v(t) - mo.hat.v(t), 1e-3);
    EXPECT_NEAR(r.joint_angles_rad.at("knee_flexion")[i], mo.thigh.v(t) - mo.leg.v(t), 1e-3);
    EXPECT_NEAR(r.joint_angles_rad.at("ankle_dorsiflexion")[i], mo.foot.v(t) - mo.leg.v(t) + kPi / 2, 1e-3);
  }
}

// The default applies the consistent fit. On this exactly rigid chain (constant lengths, rigid
// foot) it must recover the analytic lengths and angles, make every output length constant, and
// kinematics.json must say which model it was: ½HAT + near leg, the far leg absent and why.
TEST(Kinematics, ConsistentFitIsTheDefaultAndReportsTheNearLegModel) {
  const Motion mo;
  KinematicsOptions o;
  ASSERT_TRUE(o.consistent_fit);
  o.cutoff_hz = 10.0;
  const KinematicsResult r = ComputeKinematics(mo.Table(), Mass(70.0), o);
  ASSERT_TRUE(r.consistent_fitted) << r.consistent_fit_note;
  EXPECT_NEAR(r.fitted_lengths_m.at("thigh_m"), mo.l_thigh, 1e-4);
  EXPECT_NEAR(r.fitted_lengths_m.at("leg_m"), mo.l_leg, 1e-4);
  EXPECT_NEAR(r.fitted_lengths_m.at("hat_m"), mo.l_hat, 1e-4);
  EXPECT_NEAR(r.model.at("thigh").length_m, mo.l_thigh, 1e-4);
  const std::size_t n = r.time_s.size();
  double e = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = r.time_s[i];
    e = std::max(e, std::abs(r.joint_angles_rad.at("knee_flexion")[i] - (mo.thigh.v(t) - mo.leg.v(t))));
    e = std::max(e, std::abs(r.joint_angles_rad.at("hip_flexion")[i] - (mo.thigh.v(t) - mo.hat.v(t))));
    e = std::max(e, std::abs(r.joint_angles_rad.at("ankle_dorsiflexion")[i] - (mo.foot.v(t) - mo.leg.v(t) + kPi / 2)));
    const double d = std::hypot(r.landmarks_m.x[LandmarkIndex(Landmark::kTrochanter)][i] - r.landmarks_m.x[LandmarkIndex(Landmark::kCondyle)][i],
                                r.landmarks_m.y[LandmarkIndex(Landmark::kTrochanter)][i] - r.landmarks_m.y[LandmarkIndex(Landmark::kCondyle)][i]);
    ASSERT_NEAR(d, r.fitted_lengths_m.at("thigh_m"), 1e-9) << i;
  }
  EXPECT_LT(e * 180 / kPi, 0.05);  // the same bar as the filtered markers' (every frame)
  const std::filesystem::path dir = std::filesystem::path(SAGITTA_BINARY_DIR) / "kinematics_test_biomodel";
  std::filesystem::remove_all(dir);
  WriteKinematicsDir(dir, r);
  const nlohmann::json j = ReadJsonFile(dir / "kinematics.json");
  EXPECT_TRUE(j["consistent_fit"]["applied"].get<bool>());
  EXPECT_NE(j["biomodel"]["model"].get<std::string>().find("½HAT + near leg: 4 segments"), std::string::npos)
      << j["biomodel"];
  EXPECT_EQ(j["biomodel"]["segments"], nlohmann::json({"hat", "thigh", "leg", "foot"}));
  ASSERT_EQ(j["biomodel"]["absent"].size(), 3u);
  for (const auto& a : j["biomodel"]["absent"]) {
    EXPECT_NE(a["reason"].get<std::string>().find("far leg not tracked"), std::string::npos) << a;
  }
  const KinematicsResult b = ReadKinematicsDir(dir);
  EXPECT_EQ(b.biomodel, r.biomodel);
  ASSERT_EQ(b.biomodel_absent.size(), 3u);
  EXPECT_EQ(b.biomodel_absent[0].name, "far_thigh");
  // Without the shoulder (issue 12 item 1): the fit of the segments present (thigh, leg, foot with
  // the heel as a rigid point of the foot, kinematics/chain_fit.h) is applied; the ½HAT and the
  // hip angle are reported absent, never invented; the knee and ankle angles agree with the
  // six-landmark fit's (same rigid data) to 0.5 deg.
  LandmarkTable t = mo.Table();
  t.x[LandmarkIndex(Landmark::kShoulder)].clear();
  t.y[LandmarkIndex(Landmark::kShoulder)].clear();
  const KinematicsResult r2 = ComputeKinematics(t, Mass(70.0), o);
  EXPECT_TRUE(r2.consistent_fitted) << r2.consistent_fit_note;
  EXPECT_NE(r2.biomodel.find("partial chain: 3 segments (thigh, leg, foot)"), std::string::npos) << r2.biomodel;
  ASSERT_FALSE(r2.biomodel_absent.empty());
  EXPECT_EQ(r2.biomodel_absent[0].name, "hat");
  EXPECT_EQ(r2.model.count("hat"), 0u);
  EXPECT_TRUE(std::isnan(r2.joint_angles_rad.at("hip_flexion")[50]));
  for (const char* a : {"knee_flexion", "ankle_dorsiflexion"}) {
    EXPECT_NEAR(r2.joint_angles_rad.at(a)[50], r.joint_angles_rad.at(a)[50], 0.5 * std::numbers::pi / 180) << a;
  }
}

// Right -> left in the lab: detected, mirrored, and the walking-frame results are the same.
TEST(Kinematics, RightToLeftIsMirroredToTheWalkingFrame) {
  const Motion mo;
  const KinematicsResult a = ComputeKinematics(mo.Table(false), Mass(70.0), Opt());
  const KinematicsResult b = ComputeKinematics(mo.Table(true), Mass(70.0), Opt());
  EXPECT_EQ(b.walking_direction, "right_to_left");
  for (const char* s : {"hat", "thigh", "leg", "foot"}) {
    for (std::size_t i = 0; i < a.time_s.size(); ++i) {
      ASSERT_NEAR(a.segments.at(s).angle_rad[i], b.segments.at(s).angle_rad[i], 1e-9) << s << " " << i;
      ASSERT_NEAR(a.segments.at(s).com_a_mps2[i].x(), b.segments.at(s).com_a_mps2[i].x(), 1e-6) << s << " " << i;
    }
  }
  for (std::size_t i = 0; i < a.time_s.size(); ++i) {
    ASSERT_NEAR(a.landmarks_m.x[1][i], b.landmarks_m.x[1][i], 1e-9);
  }
}

TEST(Kinematics, MissingLandmarksAreReportedNotInvented) {
  const Motion mo;
  LandmarkTable t = mo.Table();
  t.x[LandmarkIndex(Landmark::kShoulder)].clear();
  t.y[LandmarkIndex(Landmark::kShoulder)].clear();
  // A gap in the heel: the foot is NaN there, not interpolated.
  for (int i = 100; i < 120; ++i) t.x[LandmarkIndex(Landmark::kHeel)][i] = t.y[LandmarkIndex(Landmark::kHeel)][i] = NAN;
  const KinematicsResult r = ComputeKinematics(t, Mass(70.0), Opt());
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0].name, "hat");
  EXPECT_NE(r.missing[0].reason.find("shoulder"), std::string::npos);
  EXPECT_EQ(r.model.count("hat"), 0u);
  EXPECT_TRUE(std::isnan(r.joint_angles_rad.at("hip_flexion")[50]));
  EXPECT_TRUE(std::isfinite(r.joint_angles_rad.at("knee_flexion")[50]));
  EXPECT_TRUE(std::isnan(r.segments.at("foot").angle_rad[110]));
  EXPECT_TRUE(std::isfinite(r.segments.at("foot").angle_rad[99]));
  EXPECT_TRUE(std::isfinite(r.segments.at("foot").angle_rad[120]));
  // The angle after the gap is still right (each run filtered and splined on its own).
  EXPECT_NEAR(r.segments.at("foot").angle_rad[150], mo.foot.v(1.5), 1e-3);
}

// A 30 fps video tracked at 25 Hz: each sample is the decoded frame nearest to k/25 s, so the
// times are up to half a source frame (16.7 ms) off a uniform grid. The kinematics resample each
// coordinate onto the grid (cubic spline through the samples at their own times), say so, and the
// segment angles then match the analytic motion at the grid times as closely as from samples
// taken on the grid itself.
TEST(Kinematics, NearestFrameSamplingOfA30FpsVideoIsResampledOntoAUniformGrid) {
  const Motion mo;
  auto table = [&](bool nearest_30fps) {
    LandmarkTable t;
    t.unit = "m";
    for (int k = 0; k < 75; ++k) {  // 3 s at 25 Hz
      const double time = nearest_30fps ? std::round(k / 25.0 * 30.0) / 30.0 : k / 25.0;
      t.frame.push_back(nearest_30fps ? std::lround(k / 25.0 * 30.0) : k);
      t.time_s.push_back(time);
      const auto m = mo.At(time);
      for (Landmark l : kAllLandmarks) {
        t.x[LandmarkIndex(l)].push_back(m.at(std::string(LandmarkName(l))).p.x());
        t.y[LandmarkIndex(l)].push_back(m.at(std::string(LandmarkName(l))).p.y());
      }
    }
    return t;
  };
  KinematicsOptions o = Opt();
  o.cutoff_hz = 8.0;
  const KinematicsResult uniform = ComputeKinematics(table(false), Mass(70.0), o);
  EXPECT_TRUE(uniform.time_grid_note.empty());
  const KinematicsResult r = ComputeKinematics(table(true), Mass(70.0), o);
  EXPECT_NE(r.time_grid_note.find("resampled onto a uniform grid"), std::string::npos) << r.time_grid_note;
  EXPECT_NEAR(r.sample_rate_hz, 25.0, 0.05);
  double worst_uniform = 0.0, worst = 0.0;
  for (std::size_t i = 5; i + 5 < r.time_s.size(); ++i) {  // away from the ends' padding
    EXPECT_NEAR(r.time_s[i] - r.time_s[i - 1], r.time_s[1] - r.time_s[0], 1e-9);
    worst = std::max(worst, std::abs(r.segments.at("leg").angle_rad[i] - mo.leg.v(r.time_s[i])));
    worst_uniform = std::max(worst_uniform, std::abs(uniform.segments.at("leg").angle_rad[i] - mo.leg.v(uniform.time_s[i])));
  }
  std::printf("leg angle worst error: %.5f rad resampled, %.5f rad sampled on the grid\n", worst, worst_uniform);
  EXPECT_LT(worst, 1e-3);  // 1.2e-4 rad measured (3e-5 on the grid): spline interpolation error
}

// A joint angle is one series within half a turn of its median. Wrong foot markers (a tracker on
// other blobs) can turn the foot's marker vector once round over a few frames; the segment angle,
// unwrapped in time, then carries a whole turn into every later frame, and the joint angle of the
// frames on the other side of the median was a turn away (345 deg of dorsiflexion on a sweep
// clip, for a true -15). Here the metatarsal circles the heel once over frames 140-169.
TEST(Kinematics, JointAnglesStayWithinHalfATurnOfTheirMedian) {
  const Motion mo;
  LandmarkTable t = mo.Table();
  const int heel = LandmarkIndex(Landmark::kHeel), met = LandmarkIndex(Landmark::kMetatarsal);
  for (int i = 140; i < 170; ++i) {
    const double a = mo.foot.v(i / mo.fs) + 2 * kPi * (i - 140) / 30.0;
    t.x[met][i] = t.x[heel][i] + mo.foot_len * std::cos(a);
    t.y[met][i] = t.y[heel][i] + mo.foot_len * std::sin(a);
  }
  const KinematicsResult r = ComputeKinematics(t, Mass(70.0), Opt());
  const std::vector<double>& ankle = r.joint_angles_rad.at("ankle_dorsiflexion");
  // Away from the corrupted frames (and the filter's reach around them) the ankle is the motion's:
  // its samples span well under half a turn, and each side of the spin agrees with the clean run.
  const KinematicsResult clean = ComputeKinematics(mo.Table(), Mass(70.0), Opt());
  double worst = 0.0;
  for (int i = 0; i < static_cast<int>(ankle.size()); ++i) {
    if (i >= 130 && i < 180) continue;
    ASSERT_TRUE(std::isfinite(ankle[i])) << i;
    worst = std::max(worst, std::abs(ankle[i] - clean.joint_angles_rad.at("ankle_dorsiflexion")[i]));
  }
  EXPECT_LT(worst, 0.01);  // 0.0014 rad measured (the filter's tail); a turn is 6.28
}

// A joint angle beyond what the joint can reach is a warning naming the joint and the frame (a
// marker is wrong there), and kinematics.json counts the frames; a plausible motion gives none.
TEST(Kinematics, JointAnglesBeyondTheirRangeAreWarnedOf) {
  const Motion mo;
  const KinematicsResult clean = ComputeKinematics(mo.Table(), Mass(70.0), Opt());
  EXPECT_TRUE(clean.joint_angles_outside_range.empty());
  for (const std::string& w : clean.warnings) EXPECT_EQ(w.find("beyond what the joint can reach"), std::string::npos) << w;
  // The malleolus taken 0.6 m forward for 0.2 s (a tracker on another blob): the shank points
  // forward of the thigh, a knee hyperextended far past -30 deg (the clean knee is 3-16 deg there).
  LandmarkTable t = mo.Table();
  const int mal = LandmarkIndex(Landmark::kMalleolus);
  for (int i = 140; i < 160; ++i) t.x[mal][i] += 0.6;
  const KinematicsResult r = ComputeKinematics(t, Mass(70.0), Opt());
  ASSERT_EQ(r.joint_angles_outside_range.count("knee_flexion"), 1u);
  const int frames = r.joint_angles_outside_range.at("knee_flexion");
  EXPECT_GE(frames, 10);
  EXPECT_LE(frames, 30);  // the 20 frames, widened a little by the filter
  bool said = false;
  for (const std::string& w : r.warnings) said |= w.rfind("knee_flexion ", 0) == 0 && w.find("at frame 1") != std::string::npos;
  EXPECT_TRUE(said);
  double min_knee = 0.0;
  for (int i = 140; i < 160; ++i) min_knee = std::min(min_knee, r.joint_angles_rad.at("knee_flexion")[i] * 180.0 / kPi);
  EXPECT_LT(min_knee, -30.0);
}

// The subject file's explicit parameters replace the table (the method paper's Table 1 style,
// CM beyond the proximal end for the ½HAT).
TEST(Kinematics, SubjectSegmentsOverrideTheTable) {
  const Motion mo;
  Subject s = Mass(56.7);
  SegmentParameters hat;
  hat.proximal = "shoulder";
  hat.distal = "trochanter";
  hat.length_m = 0.2575;
  hat.mass_kg = 19.2213;
  hat.com_from_proximal_m = -0.0355;
  hat.inertia_kgm2 = 1.03923;
  s.segments["hat"] = hat;
  SegmentParameters th;
  th.proximal = "trochanter";
  th.distal = "condyle";
  th.mass_kg = 6.0;
  s.segments["thigh"] = th;
  const KinematicsResult r = ComputeKinematics(mo.Table(), s, Opt());
  const SegmentModel& h = r.model.at("hat");
  EXPECT_EQ(h.source, "subject");
  EXPECT_DOUBLE_EQ(h.mass_kg, 19.2213);
  EXPECT_DOUBLE_EQ(h.com_from_proximal_m, -0.0355);
  EXPECT_DOUBLE_EQ(h.inertia_kgm2, 1.03923);
  // The CM lies 0.0355/0.2575 of the shoulder-trochanter vector beyond the shoulder.
  const auto m = mo.At(r.time_s[10]);
  const Eigen::Vector2d sh = m.at("shoulder").p, tr = m.at("trochanter").p;
  EXPECT_LT((r.segments.at("hat").com_m[10] - (sh - 0.0355 / 0.2575 * (tr - sh))).norm(), 1e-5);
  const SegmentModel& t = r.model.at("thigh");
  EXPECT_DOUBLE_EQ(t.mass_kg, 6.0);
  EXPECT_NEAR(t.inertia_kgm2, 6.0 * std::pow(0.323 * mo.l_thigh, 2), 1e-6);  // table radius of gyration
  EXPECT_EQ(t.source, "subject(mass_kg)+winter2009");

  SegmentParameters bad;
  bad.proximal = "elbow";
  bad.distal = "wrist";
  s.segments["arm"] = bad;
  EXPECT_THROW(ComputeKinematics(mo.Table(), s, Opt()), InputError);
}

TEST(Kinematics, FilesRoundTrip) {
  const Motion mo;
  const KinematicsResult r = ComputeKinematics(mo.Table(), Mass(70.0), Opt());
  const std::filesystem::path dir = std::filesystem::path(SAGITTA_BINARY_DIR) / "kinematics_test_roundtrip";
  std::filesystem::remove_all(dir);
  WriteKinematicsDir(dir, r);
  for (const char* f : {"landmarks_m.csv", "segments.csv", "angles.csv", "cycles.csv", "residuals.csv", "kinematics.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const KinematicsResult b = ReadKinematicsDir(dir);
  EXPECT_EQ(b.walking_direction, r.walking_direction);
  EXPECT_NEAR(b.sample_rate_hz, r.sample_rate_hz, 1e-9);
  ASSERT_EQ(b.model.size(), r.model.size());
  for (const auto& [name, m] : r.model) {
    const SegmentModel& c = b.model.at(name);
    EXPECT_EQ(c.proximal, m.proximal);
    EXPECT_NEAR(c.length_m, m.length_m, 1e-12);
    EXPECT_NEAR(c.inertia_kgm2, m.inertia_kgm2, 1e-12);
    const SegmentKinematics &k1 = r.segments.at(name), &k2 = b.segments.at(name);
    for (std::size_t i = 0; i < r.time_s.size(); ++i) {
      ASSERT_NEAR(k1.angle_rad[i], k2.angle_rad[i], 1e-8);
      ASSERT_NEAR(k1.alpha_radps2[i], k2.alpha_radps2[i], 1e-6 * (1 + std::abs(k1.alpha_radps2[i])));
      ASSERT_NEAR((k1.com_a_mps2[i] - k2.com_a_mps2[i]).norm(), 0.0, 1e-6 * (1 + k1.com_a_mps2[i].norm()));
    }
  }
  EXPECT_EQ(b.events.size(), r.events.size());
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    ASSERT_NEAR(b.joint_angles_rad.at("knee_flexion")[i], r.joint_angles_rad.at("knee_flexion")[i], 1e-8);
  }
  // A directory without kinematics.json is not a kinematics output.
  std::filesystem::remove(dir / "kinematics.json");
  EXPECT_THROW(ReadKinematicsDir(dir), InputError);
}

TEST(Kinematics, EventsFromForcesAndCycles) {
  const Motion mo;
  // Stance from 0.5 s to 1.1 s: fy a half-sine of 700 N (1000 Hz).
  std::vector<double> t, fy;
  for (int i = 0; i <= 3000; ++i) {
    t.push_back(i / 1000.0);
    const double s = (t.back() - 0.5) / 0.6;
    fy.push_back(s > 0 && s < 1 ? 700 * std::sin(kPi * s) : 0.0);
  }
  TimeSeries f(t);
  f.AddColumn("fx_N", std::vector<double>(t.size(), 0.0));
  f.AddColumn("fy_N", fy);
  f.AddColumn("cop_x_m", std::vector<double>(t.size(), 1.0));
  KinematicsOptions o = Opt();
  const KinematicsResult r = ComputeKinematics(mo.Table(), Mass(70.0), o, &f);
  std::vector<GaitEvent> fe;
  for (const auto& e : r.events) {
    if (e.source == "forces") fe.push_back(e);
  }
  ASSERT_EQ(fe.size(), 2u);
  // 20 N threshold of a 700 N half sine of 0.6 s: asin(20/700) * 0.6 / pi = 5.5 ms after contact.
  const double d = std::asin(20.0 / 700.0) * 0.6 / kPi;
  EXPECT_EQ(fe[0].type, "heel_strike");
  EXPECT_NEAR(fe[0].time_s, 0.5 + d, 1e-4);
  EXPECT_EQ(fe[0].frame, 51);
  EXPECT_EQ(fe[1].type, "toe_off");
  EXPECT_NEAR(fe[1].time_s, 1.1 - d, 1e-4);
  // Kinematic heel strikes of this periodic motion are 1/0.9 s apart; a cycle spans two of them.
  std::vector<double> hs;
  for (const auto& e : r.events) {
    if (e.source == "kinematics" && e.type == "heel_strike") hs.push_back(e.time_s);
  }
  ASSERT_GE(hs.size(), 2u);
  EXPECT_NEAR(hs[1] - hs[0], 1 / 0.9, 0.02);
  ASSERT_EQ(r.cycles.size(), hs.size() - 1);
  const auto& c = r.cycles[0];
  ASSERT_EQ(c.percent.size(), 101u);
  // The knee curve at 50 % is the knee angle at the cycle's middle time.
  const double tm = 0.5 * (c.start_s + c.end_s);
  EXPECT_NEAR(c.curves_deg.at("knee_flexion_deg")[50], (mo.thigh.v(tm) - mo.leg.v(tm)) * 180 / kPi, 0.05);
}

TEST(Kinematics, BadInputIsAnInputError) {
  const Motion mo;
  LandmarkTable px = mo.Table();
  px.unit = "px";
  EXPECT_THROW(ComputeKinematics(px, Mass(70.0), Opt()), InputError);
  LandmarkTable jitter = mo.Table();
  jitter.time_s[10] += 0.006;  // 0.6 dt off the grid: not a nearest-frame sampling (< 0.5 dt) either
  EXPECT_THROW(ComputeKinematics(jitter, Mass(70.0), Opt()), InputError);
  LandmarkTable jitter_less = mo.Table();
  jitter_less.time_s[10] += 0.004;  // 0.4 dt: resampled onto the grid (refused before 22 Dec 2026)
  EXPECT_FALSE(ComputeKinematics(jitter_less, Mass(70.0), Opt()).time_grid_note.empty());
  KinematicsOptions o = Opt();
  o.cutoff_hz = 60.0;  // above Nyquist (50 Hz)
  try {
    ComputeKinematics(mo.Table(), Mass(70.0), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Nyquist"), std::string::npos);
  }
  EXPECT_THROW(ColumnMap::Parse("ribcage=elbow"), InputError);
  EXPECT_THROW(ColumnMap::Parse("ribcage"), InputError);
  EXPECT_THROW(ColumnMap::Parse("a=heel,b=heel"), InputError);
  EXPECT_EQ(ColumnMap::Parse("ribcage=shoulder,hip=trochanter").rename.at("hip"), "trochanter");
}

// At 25 and 30 Hz the residual analysis' noise band (from Nyquist / 2 = 6.25 / 7.5 Hz) lies inside
// the walking range (up to 8 Hz): its noise line is fitted to gait and it cuts gait off. Then every
// coordinate is filtered at the top of that range (KinematicsOptions::low_rate_band_rule), and the
// result says so. Signal: the motion above plus, on every coordinate, gait-like harmonics of
// 0.9 Hz up to 7.2 Hz (amplitude 0.5 mm x 8 / k: heel-strike content) and 0.2 mm white noise
// (a tracker's 0.1 px). Evidence: the filtered positions are closer to the clean ones with the
// rule than with the residual analysis' own choice.
TEST(Kinematics, AtLowFrameRatesTheCutoffIsTheWalkingRangeTop) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0002);
  for (double fs : {25.0, 30.0, 50.0}) {
    Motion mo;
    mo.fs = fs;
    mo.seconds = 6.0;
    LandmarkTable clean = mo.Table();
    for (int l = 0; l < kNumLandmarks; ++l) {
      for (std::size_t i = 0; i < clean.time_s.size(); ++i) {
        const double t = clean.time_s[i];
        for (int k = 3; k <= 8; ++k) {
          const double a = 0.0005 * 8.0 / k, w = 2 * kPi * 0.9 * k;
          clean.x[l][i] += a * std::sin(w * t + l + k);
          clean.y[l][i] += a * std::cos(w * t + 2 * l + k);
        }
      }
    }
    LandmarkTable noisy = clean;
    for (int l = 0; l < kNumLandmarks; ++l) {
      for (double& v : noisy.x[l]) v += noise(rng);
      for (double& v : noisy.y[l]) v += noise(rng);
    }
    KinematicsOptions rule;  // defaults, but no fit: the filter alone
    rule.consistent_fit = false;
    rule.report_consistent_fit = false;
    KinematicsOptions residual = rule;
    residual.low_rate_band_rule = false;
    const KinematicsResult a = ComputeKinematics(noisy, Mass(70.0), rule);
    const KinematicsResult b = ComputeKinematics(noisy, Mass(70.0), residual);
    auto rms = [&](const KinematicsResult& r) {
      double ss = 0;
      int n = 0;
      for (int l = 0; l < kNumLandmarks; ++l) {
        for (std::size_t i = 10; i + 10 < clean.time_s.size(); ++i) {
          ss += std::pow(r.landmarks_m.x[l][i] - clean.x[l][i], 2) + std::pow(r.landmarks_m.y[l][i] - clean.y[l][i], 2);
          n += 2;
        }
      }
      return std::sqrt(ss / n);
    };
    double lowest_residual_choice = 1e9;
    for (const CoordinateFilterInfo& f : b.filters) lowest_residual_choice = std::min(lowest_residual_choice, f.cutoff_hz);
    std::printf("%.0f Hz: rule '%s', cut-off %.2f Hz, position RMS error %.3f mm; residual analysis alone: "
                "lowest choice %.2f Hz, %.3f mm\n",
                fs, a.cutoff_rule.c_str(), a.force_filter.cutoff_hz, 1000 * rms(a), lowest_residual_choice, 1000 * rms(b));
    EXPECT_EQ(b.cutoff_rule, "residual_analysis");
    if (fs < 32.0) {
      EXPECT_TRUE(rule.ResidualAnalysisInapplicable(fs));
      EXPECT_EQ(a.cutoff_rule, "walking_band_top");
      EXPECT_NE(a.cutoff_rule_note.find("residual analysis does not apply"), std::string::npos) << a.cutoff_rule_note;
      for (const CoordinateFilterInfo& f : a.filters) {
        EXPECT_DOUBLE_EQ(f.cutoff_hz, 8.0) << f.column;
        EXPECT_FALSE(f.residual.cutoff_hz.empty()) << f.column;  // still run, for the report
      }
      EXPECT_DOUBLE_EQ(a.force_filter.cutoff_hz, 8.0);
      EXPECT_LT(lowest_residual_choice, 7.0);    // the analysis cuts into the 7.2 Hz content
      EXPECT_LT(rms(a), 0.8 * rms(b)) << fs;     // and the rule keeps it
    } else {
      EXPECT_FALSE(rule.ResidualAnalysisInapplicable(fs));
      EXPECT_EQ(a.cutoff_rule, "residual_analysis");
      EXPECT_EQ(rms(a), rms(b));
    }
  }
  KinematicsOptions given;
  given.cutoff_hz = 6.0;
  EXPECT_FALSE(given.ResidualAnalysisInapplicable(25.0));
  EXPECT_EQ(ComputeKinematics(Motion().Table(), Mass(70.0), given).cutoff_rule, "given");
}

}  // namespace
}  // namespace sagitta
