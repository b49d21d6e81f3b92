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

TEST(Grf, ReproducesWintersStanceRetimed) {
  const GaitModel model;
  WalkOptions wo;
  const Walk walk(model, wo);
  const TimeSeries f = MakePlateForces(walk, {});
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
  const TimeSeries fa = MakePlateForces(Walk(model, a), {});
  const TimeSeries fb = MakePlateForces(Walk(model, b), {});
  double min_fx = 0;
  for (std::size_t i = 0; i < fa.rows(); ++i) {
    EXPECT_DOUBLE_EQ(fb.Column("fx_N")[i], -fa.Column("fx_N")[i]);
    EXPECT_DOUBLE_EQ(fb.Column("fy_N")[i], fa.Column("fy_N")[i]);
    min_fx = std::min(min_fx, fa.Column("fx_N")[i]);
  }
  // Winter's braking peak: Rx = -114.2 N at frame 35 (on a sample, so reached to interpolation).
  EXPECT_NEAR(min_fx, -114.2, 2.0);
}

}  // namespace
}  // namespace sagitta::synth
