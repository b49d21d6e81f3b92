// Winter's Appendix A trial (testdata/winter, README_upstream.txt): the kinematics pipeline on the
// raw coordinates of Table A.1 against Winter's own filtered markers (A.2), segment kinematics
// (A.3) and joint angles (A.4). Tolerances are the issue's: positions 3 mm RMS, thigh and leg
// angles 1 deg RMS, CM accelerations r >= 0.99; the ends of the trial are checked on their own.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "kinematics/kinematics.h"

namespace sagitta {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
const std::string kData = std::string(SAGITTA_TESTDATA_DIR) + "/winter/";
const char* kMap = "ribcage=shoulder,hip=trochanter,knee=condyle,ankle=malleolus,heel=heel,met5=metatarsal";
// The same with the fibula head in the condyle's slot: gives Winter's A.4 leg line (fibula ->
// malleolus) as this run's "leg" angle.
const char* kFibulaMap = "ribcage=shoulder,hip=trochanter,fibula=condyle,ankle=malleolus,heel=heel,met5=metatarsal";

TimeSeries Table(const char* name) {
  CsvReadOptions o;
  o.text_suffixes = {"state"};
  return ReadTimeSeriesCsv(kData + name, o);
}

// The subject of Winter's tables: 56.7 kg; ½HAT CM as in the method paper's Table 1 (which models
// this very trial): 0.0355 m beyond the rib-cage marker on the trochanter -> rib-cage line.
Subject WinterSubject() {
  Subject s;
  s.mass_kg = 56.7;
  SegmentParameters hat;
  hat.proximal = "shoulder";
  hat.distal = "trochanter";
  hat.com_from_proximal_m = -0.0355;
  s.segments["hat"] = hat;
  return s;
}

double Rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t lo = 0, std::size_t hi = 0) {
  if (hi == 0) hi = a.size();
  double ss = 0;
  int n = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    if (std::isfinite(a[i]) && std::isfinite(b[i])) {
      ss += (a[i] - b[i]) * (a[i] - b[i]);
      ++n;
    }
  }
  return n ? std::sqrt(ss / n) : NAN;
}

double Corr(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= a.size();
  mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> Deg(const std::vector<double>& rad) {
  std::vector<double> d(rad);
  for (double& x : d) x *= kDeg;
  return d;
}

// Angle of the line a -> b (degrees) per frame, from the pipeline's landmarks.
std::vector<double> LineAngle(const LandmarkTable& t, Landmark a, Landmark b) {
  std::vector<double> v(t.rows());
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = kDeg * std::atan2(t.y[LandmarkIndex(b)][i] - t.y[LandmarkIndex(a)][i],
                             t.x[LandmarkIndex(b)][i] - t.x[LandmarkIndex(a)][i]);
  }
  return v;
}

KinematicsOptions WinterOptions() {
  KinematicsOptions o;
  o.consistent_fit = false;  // compare the filter itself with Winter's filtered markers
  // One cut-off for every coordinate, as Winter did. 5 Hz: residual analysis picks 3.4-6.8 Hz
  // per coordinate here (median 5.6 Hz); with those per-coordinate cut-offs the leg's CM y
  // acceleration correlates only r = 0.975 with A.3 (printed by PerCoordinateResidualCutoffs).
  o.cutoff_hz = 5.0;
  o.anthropometry = AnthropometricTable::kWinterAppendixA;
  return o;
}

class WinterTrial : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    input_ = new LandmarkTable(ReadLandmarksMapped(kData + "winter_A1_raw_coordinates_cm.flat.csv", ColumnMap::Parse(kMap)));
    result_ = new KinematicsResult(ComputeKinematics(*input_, WinterSubject(), WinterOptions()));
    const LandmarkTable fib = ReadLandmarksMapped(kData + "winter_A1_raw_coordinates_cm.flat.csv", ColumnMap::Parse(kFibulaMap));
    fibula_ = new KinematicsResult(ComputeKinematics(fib, WinterSubject(), WinterOptions()));
  }
  static void TearDownTestSuite() {
    delete input_;
    delete result_;
    delete fibula_;
  }
  static LandmarkTable* input_;
  static KinematicsResult* result_;
  static KinematicsResult* fibula_;
};
LandmarkTable* WinterTrial::input_ = nullptr;
KinematicsResult* WinterTrial::result_ = nullptr;
KinematicsResult* WinterTrial::fibula_ = nullptr;

TEST_F(WinterTrial, ReadsTheTableAndWalksTowardPlusX) {
  EXPECT_EQ(input_->rows(), 106u);
  EXPECT_EQ(input_->unit, "m");
  EXPECT_NEAR(input_->x[LandmarkIndex(Landmark::kHeel)][0], 0.0295, 1e-12);  // 2.95 cm
  EXPECT_EQ(result_->walking_direction, "left_to_right");
  EXPECT_NEAR(result_->sample_rate_hz, 105 / 1.501, 1e-9);
  EXPECT_TRUE(result_->missing.empty());
  for (const auto& f : result_->filters) {
    std::printf("%-16s cut-off %.2f Hz (residual analysis %.2f%s)\n", f.column.c_str(), f.cutoff_hz,
                f.residual_cutoff_hz, f.clamped ? ", clamped" : "");
  }
}

// Filtered positions vs Table A.2, every frame, and the first / last 3 frames on their own.
TEST_F(WinterTrial, FilteredPositionsWithin3mmOfTableA2) {
  const TimeSeries a2 = Table("winter_A2_filtered_marker_kinematics.flat.csv");
  const std::vector<std::pair<Landmark, std::string>> pairs = {
      {Landmark::kShoulder, "ribcage"},
      {Landmark::kTrochanter, "hip_greater_trochanter"},
      {Landmark::kCondyle, "knee_lat_femoral_epicondyle"},
      {Landmark::kMalleolus, "ankle_lat_malleolus"},
      {Landmark::kHeel, "heel"}};
  const LandmarkTable& f = result_->landmarks_m;
  const std::size_t n = f.rows();
  for (const auto& [l, w] : pairs) {
    for (int axis = 0; axis < 2; ++axis) {
      const std::vector<double>& ours = axis == 0 ? f.x[LandmarkIndex(l)] : f.y[LandmarkIndex(l)];
      const std::vector<double>& win = a2.Column(w + (axis == 0 ? "_x_m" : "_y_m"));
      const double all = Rms(ours, win), first = Rms(ours, win, 0, 3), last = Rms(ours, win, n - 3, n);
      std::printf("%-11s %c: RMS %.2f mm, first 3 frames %.2f mm, last 3 frames %.2f mm\n",
                  std::string(LandmarkName(l)).c_str(), axis == 0 ? 'x' : 'y', 1e3 * all, 1e3 * first, 1e3 * last);
      EXPECT_LT(all, 0.003) << LandmarkName(l) << " axis " << axis;
      EXPECT_LT(first, 0.005) << LandmarkName(l) << " axis " << axis;
      EXPECT_LT(last, 0.005) << LandmarkName(l) << " axis " << axis;
    }
  }
}

TEST_F(WinterTrial, SegmentAnglesMatchTableA3) {
  const TimeSeries a3 = Table("winter_A3_segment_linear_angular_kinematics.flat.csv");
  const double thigh = Rms(Deg(result_->segments.at("thigh").angle_rad), a3.Column("thigh_theta_deg"));
  const double leg = Rms(Deg(result_->segments.at("leg").angle_rad), a3.Column("leg_theta_deg"));
  const double hat = Rms(Deg(result_->segments.at("hat").angle_rad), a3.Column("halfHAT_theta_deg"));
  // A.3's foot angle is the line MT5 -> ankle (README_upstream.txt), not our heel -> metatarsal.
  const double foot = Rms(LineAngle(result_->landmarks_m, Landmark::kMetatarsal, Landmark::kMalleolus),
                          a3.Column("foot_theta_deg"));
  std::printf("segment angle RMS vs A.3: thigh %.2f, leg %.2f, hat %.2f, foot (MT5->ankle) %.2f deg\n", thigh, leg,
              hat, foot);
  EXPECT_LT(thigh, 1.0);
  EXPECT_LT(leg, 1.0);
  EXPECT_LT(hat, 1.0);
  EXPECT_LT(foot, 1.5);  // A.3's foot used Winter's filtered MT5, which A.2 does not give
}

// A.4's joint angles: hip = thigh - HAT (ours directly); knee and ankle use the fibula head for
// the leg line (the fibula run).
TEST_F(WinterTrial, JointAnglesMatchTableA4WithItsLegLine) {
  const TimeSeries a4 = Table("winter_A4_joint_angular_kinematics.flat.csv");
  const std::vector<double> thigh = Deg(result_->segments.at("thigh").angle_rad);
  const std::vector<double> leg_fib = Deg(fibula_->segments.at("leg").angle_rad);
  const std::vector<double> foot = Deg(result_->segments.at("foot").angle_rad);
  std::vector<double> knee(thigh.size()), ankle(thigh.size());
  for (std::size_t i = 0; i < thigh.size(); ++i) {
    knee[i] = thigh[i] - leg_fib[i];
    ankle[i] = foot[i] - leg_fib[i] + 90.0;
  }
  const double hip = Rms(Deg(result_->joint_angles_rad.at("hip_flexion")), a4.Column("hip_theta_deg"));
  const double kn = Rms(knee, a4.Column("knee_theta_deg"));
  const double an = Rms(ankle, a4.Column("ankle_theta_deg"));
  // With the condyle leg line (our convention) the knee differs by the fibula's offset angle.
  const double kn_condyle = Rms(Deg(result_->joint_angles_rad.at("knee_flexion")), a4.Column("knee_theta_deg"));
  std::printf("joint angle RMS vs A.4: hip %.2f, knee (fibula line) %.2f, ankle (fibula line) %.2f deg; "
              "knee with the condyle line %.2f deg\n", hip, kn, an, kn_condyle);
  EXPECT_LT(hip, 1.0);
  EXPECT_LT(kn, 1.0);
  EXPECT_LT(an, 1.5);
  EXPECT_GT(kn_condyle, 2.0);  // the definitions differ, and the check can tell
}

TEST_F(WinterTrial, CentreOfMassKinematicsMatchTableA3) {
  const TimeSeries a3 = Table("winter_A3_segment_linear_angular_kinematics.flat.csv");
  const std::size_t n = result_->time_s.size();
  // The ½HAT is printed but not asserted: A.3's ½HAT CM is not a fixed point of the trochanter ->
  // rib-cage line (least squares over the 106 frames: 1.19 of the line, 9.9 mm RMS residual,
  // drifting from +1.2 cm to -1.7 cm in y), so no segment model reproduces it from these markers.
  for (const auto& [seg, win] : std::vector<std::pair<std::string, std::string>>{
           {"foot", "foot"}, {"leg", "leg"}, {"thigh", "thigh"}, {"hat", "halfHAT"}}) {
    const bool assert_cm = seg != "hat";
    const SegmentKinematics& k = result_->segments.at(seg);
    for (int c = 0; c < 2; ++c) {
      const char* xy = c == 0 ? "x" : "y";
      std::vector<double> p(n), a(n);
      for (std::size_t i = 0; i < n; ++i) {
        p[i] = k.com_m[i](c);
        a[i] = k.com_a_mps2[i](c);
      }
      const std::vector<double>& wp = a3.Column(win + "_com_" + xy + "_m");
      const std::vector<double>& wa = a3.Column(win + "_com_a" + xy + "_mps2");
      const double r = Corr(a, wa);
      const double pos = Rms(p, wp);
      const double acc = Rms(a, wa), acc_first = Rms(a, wa, 0, 2), acc_last = Rms(a, wa, n - 2, n);
      double wrms = 0;
      for (double v : wa) wrms += v * v;
      wrms = std::sqrt(wrms / n);
      std::printf("%-5s CM %s: position RMS %.1f mm; acceleration r = %.4f, RMS %.2f m/s^2 (signal %.2f), "
                  "first 2 frames %.2f, last 2 frames %.2f\n",
                  seg.c_str(), xy, 1e3 * pos, r, acc, wrms, acc_first, acc_last);
      if (!assert_cm) continue;
      EXPECT_GE(r, 0.99) << seg << " " << xy;
      EXPECT_LT(pos, 0.002) << seg << " " << xy;
      // Ends: the acceleration error of the first and last two frames stays below the signal's
      // RMS (with odd-reflection padding instead: foot x 22 m/s^2 at frames 1-2, 1.6x the RMS).
      EXPECT_LT(acc_first, wrms) << seg << " " << xy;
      EXPECT_LT(acc_last, wrms) << seg << " " << xy;
    }
    const double w = Corr(k.omega_radps, a3.Column(win + "_omega_radps"));
    const double al = Corr(k.alpha_radps2, a3.Column(win + "_alpha_radps2"));
    std::printf("%-5s omega r = %.4f, alpha r = %.4f\n", seg.c_str(), w, al);
    EXPECT_GE(w, 0.99) << seg;
    if (assert_cm) {
      EXPECT_GE(al, 0.95) << seg;  // the ½HAT's alpha is mostly noise (r = 0.94)
    }
  }
}

// The default per-coordinate residual-analysis cut-offs: positions and angles still within the
// issue's bars (the CM accelerations are what needs Winter's single cut-off, see WinterOptions).
TEST(WinterTrialResidual, PerCoordinateResidualCutoffs) {
  const LandmarkTable in = ReadLandmarksMapped(kData + "winter_A1_raw_coordinates_cm.flat.csv", ColumnMap::Parse(kMap));
  KinematicsOptions o = WinterOptions();
  o.cutoff_hz = 0.0;
  const KinematicsResult r = ComputeKinematics(in, WinterSubject(), o);
  for (const auto& f : r.filters) {
    std::printf("%-16s residual analysis %.2f Hz (noise residual %.2f mm)\n", f.column.c_str(), f.cutoff_hz,
                1e3 * f.residual.noise_residual);
    EXPECT_GE(f.cutoff_hz, 3.0);
    EXPECT_LE(f.cutoff_hz, 7.0);
  }
  const TimeSeries a2 = Table("winter_A2_filtered_marker_kinematics.flat.csv");
  EXPECT_LT(Rms(r.landmarks_m.y[LandmarkIndex(Landmark::kHeel)], a2.Column("heel_y_m")), 0.003);
  EXPECT_LT(Rms(r.landmarks_m.x[LandmarkIndex(Landmark::kCondyle)], a2.Column("knee_lat_femoral_epicondyle_x_m")), 0.003);
  const TimeSeries a3 = Table("winter_A3_segment_linear_angular_kinematics.flat.csv");
  const double thigh = Rms(Deg(r.segments.at("thigh").angle_rad), a3.Column("thigh_theta_deg"));
  const double leg = Rms(Deg(r.segments.at("leg").angle_rad), a3.Column("leg_theta_deg"));
  std::printf("per-coordinate cut-offs: thigh %.2f deg, leg %.2f deg RMS vs A.3\n", thigh, leg);
  EXPECT_LT(thigh, 1.0);
  EXPECT_LT(leg, 1.0);
}

// Heel contacts (HCR) at frames 28 and 97 and the toe-off (TOR) at frame 70 (frame 1 is at the
// trial's edge, where no extremum can be seen).
TEST_F(WinterTrial, GaitEventsFromKinematics) {
  std::vector<long long> hs, to;
  for (const GaitEvent& e : result_->events) {
    std::printf("%s at frame %lld (%.3f s, %s)\n", e.type.c_str(), e.frame, e.time_s, e.source.c_str());
    (e.type == "heel_strike" ? hs : to).push_back(e.frame);
  }
  ASSERT_EQ(hs.size(), 2u);
  ASSERT_EQ(to.size(), 1u);
  EXPECT_NEAR(hs[0], 28, 2);
  EXPECT_NEAR(hs[1], 97, 2);
  EXPECT_NEAR(to[0], 70, 2);
  ASSERT_EQ(result_->cycles.size(), 1u);
}

// Winter's own filter, identified from his tables: Table A.2 is Table A.1 through a 2nd-order
// Butterworth run forward and backward with a 6 Hz design cut-off per pass, WITHOUT the
// double-pass correction (-3 dB of the double pass at 4.86 Hz), to A.2's print rounding (0.1 mm,
// i.e. 0.03 mm RMS) away from the ends. With the correction (-3 dB at 6 Hz) the accelerations are
// 0.5-1.1 m/s^2 RMS off. Frames 16-91 (A.2's ends saw data beyond the trial; ours do not).
struct A2Marker {
  const char* a1;
  const char* a2;
};
constexpr A2Marker kA2Markers[] = {{"hip", "hip_greater_trochanter"}, {"knee", "knee_lat_femoral_epicondyle"},
                                   {"ankle", "ankle_lat_malleolus"}, {"ribcage", "ribcage"},
                                   {"heel", "heel"}, {"fibula", "fibula_head"}};
constexpr double kWinterRateHz = 105 / 1.501;

std::vector<double> RawMetres(const TimeSeries& a1, const std::string& column) {
  std::vector<double> v = a1.Column(column);
  for (double& x : v) x /= 100.0;
  return v;
}

TEST(WinterTrialFilter, WintersDesignReproducesTableA2) {
  const TimeSeries a1 = Table("winter_A1_raw_coordinates_cm.flat.csv");
  const TimeSeries a2 = Table("winter_A2_filtered_marker_kinematics.flat.csv");
  const double fs = kWinterRateHz;
  for (const A2Marker& m : kA2Markers) {
    for (const std::string c : {"x", "y"}) {
      const std::vector<double> raw = RawMetres(a1, std::string(m.a1) + "_" + c + "_cm");
      const std::vector<double> ref = a2.Column(std::string(m.a2) + "_" + c + "_m");
      const std::vector<double> refa = a2.Column(std::string(m.a2) + "_a" + c + "_mps2");
      double rms_pos[2], rms_acc[2];
      for (int corrected = 0; corrected < 2; ++corrected) {
        ButterworthOptions o;
        o.cutoff_hz = 6.0;
        o.double_pass_correction = corrected == 1;
        const std::vector<double> f = ButterworthFiltFilt(raw, fs, o);
        std::vector<double> acc(f.size(), NAN);
        for (std::size_t i = 1; i + 1 < f.size(); ++i) acc[i] = (f[i + 1] - 2 * f[i] + f[i - 1]) * fs * fs;
        rms_pos[corrected] = Rms(f, ref, 15, 91);
        rms_acc[corrected] = Rms(acc, refa, 15, 91);
      }
      std::printf("  %-8s %s: 6 Hz per pass (uncorrected) %.3f mm %.3f m/s^2 | -3 dB at 6 Hz %.3f mm %.3f m/s^2\n",
                  m.a1, c.c_str(), 1000 * rms_pos[0], rms_acc[0], 1000 * rms_pos[1], rms_acc[1]);
      EXPECT_LT(rms_pos[0], 0.25e-3) << m.a1 << " " << c;
      EXPECT_LT(rms_acc[0], 0.15) << m.a1 << " " << c;
      EXPECT_GT(rms_acc[1], 0.4) << m.a1 << " " << c;
    }
  }
}

// The end padding judged on ends that are NOT the trial's: windows of A.1 of 75-100 frames that
// start at frame 1 and end inside the trial, or end at frame 106 and start inside it (2 x 26
// windows x 5 markers x 2 coordinates = 520 ends), filtered with Winter's design, differentiated
// by the pipeline's not-a-knot spline; error against A.2's accelerations (interior-quality
// there) at the window's 3 end frames. The trial's own ends are not used, so this chooses the
// padding without tuning to the Winter validation (dynamics/winter_pipeline_test.cpp).
TEST(WinterTrialFilter, PredictionPaddingBeatsReflectionOnInteriorEnds) {
  const TimeSeries a1 = Table("winter_A1_raw_coordinates_cm.flat.csv");
  const TimeSeries a2 = Table("winter_A2_filtered_marker_kinematics.flat.csv");
  const double fs = kWinterRateHz;
  struct Candidate {
    std::string name;
    PadMode mode;
    int order;
    double end_frame_rms = 0, three_frame_rms = 0;
  };
  std::vector<Candidate> cands = {{"odd reflection", PadMode::kReflectOdd, 12},
                                  {"quadratic reflection", PadMode::kReflectOddQuadratic, 12}};
  for (int order : {2, 4, 8, 12, 16, 24}) cands.push_back({"prediction, order " + std::to_string(order), PadMode::kPredict, order});
  for (Candidate& cand : cands) {
    double s1 = 0, s3 = 0;
    int n1 = 0, n3 = 0;
    for (int len = 75; len <= 100; ++len) {
      for (int side = 0; side < 2; ++side) {
        const int s0 = side == 0 ? 0 : 106 - len;
        for (const A2Marker& m : kA2Markers) {
          if (std::string(m.a1) == "fibula") continue;
          for (const std::string c : {"x", "y"}) {
            const std::vector<double> raw = RawMetres(a1, std::string(m.a1) + "_" + c + "_cm");
            const std::vector<double> refa = a2.Column(std::string(m.a2) + "_a" + c + "_mps2");
            const std::vector<double> w(raw.begin() + s0, raw.begin() + s0 + len);
            std::vector<double> t(len);
            for (int i = 0; i < len; ++i) t[i] = i / fs;
            ButterworthOptions o;
            o.cutoff_hz = 6.0;
            o.double_pass_correction = false;
            o.pad = cand.mode;
            o.prediction_order = cand.order;
            const CubicSpline sp(t, ButterworthFiltFilt(w, fs, o));
            for (int k = 0; k < 3; ++k) {
              const int i = side == 0 ? len - 1 - k : k;  // the window's end inside the trial
              const double e = sp.SecondDerivative(t[i]) - refa[s0 + i];
              s3 += e * e, ++n3;
              if (k == 0) s1 += e * e, ++n1;
            }
          }
        }
      }
    }
    cand.end_frame_rms = std::sqrt(s1 / n1);
    cand.three_frame_rms = std::sqrt(s3 / n3);
    std::printf("  %-24s end frame %.2f m/s^2, last 3 frames %.2f m/s^2 RMS (%d ends)\n", cand.name.c_str(),
                cand.end_frame_rms, cand.three_frame_rms, n1);
  }
  const double odd = cands[0].end_frame_rms, quad = cands[1].end_frame_rms;
  const double predict12 = cands[5].end_frame_rms, predict2 = cands[2].end_frame_rms;
  EXPECT_LT(predict12, 0.8 * quad);
  EXPECT_LT(predict12, 0.7 * odd);
  EXPECT_LT(predict12, 0.9 * predict2);  // order 2 (one resonance) is too few for gait
}

}  // namespace
}  // namespace sagitta
