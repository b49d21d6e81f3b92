// The force-plate record against Winter's Table A.5 and the synthetic stance timing.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/landmarks.h"
#include "synth/grf.h"

namespace sagitta::synth {
namespace {

struct Plate {
  double peak_fy = 0, peak_t = 0, first_loaded = -1, last_loaded = -1, impulse = 0;
};

Plate Analyse(const TimeSeries& f) {
  Plate p;
  const auto& t = f.time_s();
  const auto& fy = f.Column("fy_N");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (fy[i] > p.peak_fy) p.peak_fy = fy[i], p.peak_t = t[i];
    if (fy[i] > 0) {
      if (p.first_loaded < 0) p.first_loaded = t[i];
      p.last_loaded = t[i];
    }
    if (i > 0) p.impulse += 0.5 * (fy[i] + fy[i - 1]) * (t[i] - t[i - 1]);
  }
  return p;
}

// Winter's samples as measured (match_motion_band = false), re-timed.
ForcesOptions AsMeasured() {
  ForcesOptions o;
  o.match_motion_band = false;
  return o;
}

TEST(Grf, ReproducesWintersStanceRetimed) {
  const GaitModel model;
  WalkOptions wo;
  const Walk walk(model, wo);
  const TimeSeries f = MakePlateForces(walk, AsMeasured());
  ASSERT_EQ(f.rows(), 4000u);  // 4 s at 1000 Hz
  EXPECT_NEAR(f.time_s()[1] - f.time_s()[0], 0.001, 1e-12);
  const Plate p = Analyse(f);
  // Winter: Ry peaks at 612.1 N (1.10 BW for 56.7 kg) at frame 60, 32 frames after HCR (frame 28).
  EXPECT_NEAR(p.peak_fy, 612.1, 1.5);
  EXPECT_NEAR(p.peak_fy / (56.7 * 9.81), 1.10, 0.01);
  const double dt = model.winter_dt_s();
  EXPECT_NEAR(p.peak_t - walk.plate_heel_contact_s(), 32 * dt, 0.0015);
  // Loaded from between Winter's frames 27 and 28 to frame 70 (TOR): heel contact -1 dt .. toe-off.
  EXPECT_GT(p.first_loaded, walk.plate_heel_contact_s() - dt);
  EXPECT_LE(p.first_loaded, walk.plate_heel_contact_s() + 0.001);
  EXPECT_NEAR(p.last_loaded, walk.plate_toe_off_s(), 0.0015);
  EXPECT_NEAR(walk.plate_toe_off_s() - walk.plate_heel_contact_s(), 42 * dt, 1e-9);
  // Impulse equals the trapezoid integral of Winter's samples (linear interpolation keeps it).
  const WinterGrf g = LoadWinterGrf(dt);
  double winter_impulse = 0;
  for (std::size_t i = 1; i < g.tau_s.size(); ++i) winter_impulse += 0.5 * (g.fy_n[i] + g.fy_n[i - 1]) * dt;
  EXPECT_NEAR(p.impulse, winter_impulse, 0.003 * winter_impulse);
}

TEST(Grf, CopIsUnderTheFootInTheLab) {
  const GaitModel model;
  for (bool rtl : {false, true}) {
    WalkOptions wo;
    wo.right_to_left = rtl;
    const Walk walk(model, wo);
    const TimeSeries f = MakePlateForces(walk, {});
    auto at = [&](double t) { return static_cast<std::size_t>(std::lround(t * 1000.0)); };
    const auto& cop = f.Column("cop_x_m");
    // At heel contact the COP is under the heel marker, at toe-off near the 5th metatarsal head
    // (Winter: COP 1.227 -> 1.486 m; heel 1.2265 m at frame 28, MT5 ~1.47 m at frame 70).
    const double hc = walk.plate_heel_contact_s(), to = walk.plate_toe_off_s();
    EXPECT_NEAR(cop[at(hc)], walk.Landmark(Landmark::kHeel, hc).x, 0.03) << rtl;
    EXPECT_NEAR(cop[at(to) - 2], walk.Landmark(Landmark::kMetatarsal, to).x, 0.05) << rtl;
    // The COP moves in the walking direction.
    EXPECT_GT(walk.Mirror() * (cop[at(to) - 2] - cop[at(hc)]), 0.2) << rtl;
  }
}

TEST(Grf, RightToLeftMirrorsFx) {
  const GaitModel model;
  WalkOptions a, b;
  b.right_to_left = true;
  const TimeSeries fa = MakePlateForces(Walk(model, a), AsMeasured());
  const TimeSeries fb = MakePlateForces(Walk(model, b), AsMeasured());
  double min_fx = 0;
  for (std::size_t i = 0; i < fa.rows(); ++i) {
    EXPECT_DOUBLE_EQ(fb.Column("fx_N")[i], -fa.Column("fx_N")[i]);
    EXPECT_DOUBLE_EQ(fb.Column("fy_N")[i], fa.Column("fy_N")[i]);
    min_fx = std::min(min_fx, fa.Column("fx_N")[i]);
  }
  // Winter's braking peak: Rx = -114.2 N at frame 35 (on a sample, so reached to interpolation).
  EXPECT_NEAR(min_fx, -114.2, 2.0);
}

// The default record shares the motion's band (grf.h): Winter's stance projected onto the gait
// model's 8 harmonics of the stride. Checked against Winter's samples themselves: the full series
// (34 harmonics of 69 samples) gives them back exactly, so the projection is the least-squares
// Fourier fit; at 8 harmonics the heel-strike transient goes (Rx +37.3 N at HCR, then -4.2 and
// -43.7 N) and the rest of the stance stays within a few per cent of body weight.
TEST(Grf, DefaultForcesShareTheMotionsBand) {
  const GaitModel model;
  ASSERT_EQ(model.harmonics(), 8);
  const WinterGrf g = LoadWinterGrf(model.winter_dt_s());
  const WinterGrf all = ProjectOntoStrideHarmonics(g, 34);
  for (std::size_t i = 0; i < g.tau_s.size(); ++i) {
    EXPECT_NEAR(all.fx_n[i], g.fx_n[i], 1e-9) << i;
    EXPECT_NEAR(all.fy_n[i], g.fy_n[i], 1e-9) << i;
    EXPECT_EQ(all.cop_x_m[i], g.cop_x_m[i]);
  }
  const WinterGrf p = ProjectOntoStrideHarmonics(g, model.harmonics());
  // Index 1 = frame 28 (HCR). The ends (frames 27, 70) stay unloaded.
  EXPECT_EQ(p.fy_n.front(), 0.0);
  EXPECT_EQ(p.fy_n.back(), 0.0);
  EXPECT_NEAR(g.fx_n[1], 37.3, 1e-9);
  EXPECT_LT(std::abs(p.fx_n[1]), 10.0);  // the transient's +37.3 N
  double worst_after_contact = 0.0, impulse_g = 0.0, impulse_p = 0.0;
  for (std::size_t i = 1; i < g.tau_s.size(); ++i) {
    if (i >= 4) {  // from frame 31, 3 frames (43 ms) after HCR
      worst_after_contact = std::max({worst_after_contact, std::abs(p.fx_n[i] - g.fx_n[i]), std::abs(p.fy_n[i] - g.fy_n[i])});
    }
    impulse_g += 0.5 * (g.fy_n[i] + g.fy_n[i - 1]);
    impulse_p += 0.5 * (p.fy_n[i] + p.fy_n[i - 1]);
  }
  const double weight_n = 56.7 * 9.81;
  EXPECT_LT(worst_after_contact, 0.04 * weight_n);  // 16.5 N measured (Ry at frame 34)
  EXPECT_NEAR(impulse_p, impulse_g, 0.01 * impulse_g);
  // MakePlateForces uses it by default.
  const Walk walk(model, WalkOptions{});
  const TimeSeries d = MakePlateForces(walk, {}), m = MakePlateForces(walk, AsMeasured());
  double max_fx_d = 0.0, max_fx_m = 0.0;
  const auto at = [&](double t) { return static_cast<std::size_t>(std::lround(t * 1000.0)); };
  for (std::size_t i = at(walk.plate_heel_contact_s() - 0.02); i < at(walk.plate_heel_contact_s() + 0.02); ++i) {
    max_fx_d = std::max(max_fx_d, walk.Mirror() * d.Column("fx_N")[i]);
    max_fx_m = std::max(max_fx_m, walk.Mirror() * m.Column("fx_N")[i]);
  }
  EXPECT_NEAR(max_fx_m, 37.3, 3.0);  // the 1 ms grid on ramps of ~3 N/ms around the sample
  EXPECT_LT(max_fx_d, 10.0);
}

}  // namespace
}  // namespace sagitta::synth
