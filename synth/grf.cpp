#include "synth/grf.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/csv.h"
#include "core/error.h"
#include "synth/winter_tables.h"

namespace sagitta::synth {

void ForcesOptions::Check() const {
  SAGITTA_CHECK_OPTION(rate_hz >= 50.0 && rate_hz <= 10000.0, "forces rate_hz", rate_hz, "in [50, 10000] Hz");
  SAGITTA_CHECK_OPTION(duration_s > 0.0, "duration", duration_s, "> 0 s");
  SAGITTA_CHECK_OPTION(force_scale > 0.0, "force_scale", force_scale, "> 0");
}

WinterGrf LoadWinterGrf(double winter_dt_s) {
  CsvReadOptions read;
  read.require_frame = false;
  read.text_suffixes = {"state"};
  const TimeSeries ts = ParseTimeSeriesCsv(WinterTableA5Csv(), "winter_A5_reaction_forces_moments_grf", read);
  const auto& frame = ts.frame();
  SAGITTA_CHECK(ts.has_frame());
  const auto& rx = ts.Column("foot_ground_Rx_N");
  const auto& ry = ts.Column("foot_ground_Ry_N");
  const auto& cop = ts.Column("foot_ground_copx_m");
  WinterGrf g;
  for (std::size_t i = 0; i < ts.rows(); ++i) {
    const long long f = frame[i];
    if (f < 27 || f > 70) continue;
    g.tau_s.push_back((f - 1) * winter_dt_s);
    g.fx_n.push_back(rx[i]);
    g.fy_n.push_back(ry[i]);
    g.cop_x_m.push_back(cop[i]);
  }
  SAGITTA_CHECK(g.tau_s.size() == 44 && g.fy_n.front() == 0.0 && g.fy_n.back() == 0.0,
                "Winter A.5 stance frames 27..70 expected");
  // COP is undefined (0 in the table) where there is no load: hold the stance's end values.
  g.cop_x_m.front() = g.cop_x_m[1];
  g.cop_x_m.back() = g.cop_x_m[g.cop_x_m.size() - 2];
  return g;
}

WinterGrf ProjectOntoStrideHarmonics(const WinterGrf& g, int harmonics) {
  // Winter's toe-off-to-toe-off stride: frames 1..69 (frame 70 is frame 1 of the next), sample j
  // = frame - 1. g holds frames 27..70; every other frame of the stride is unloaded.
  constexpr int kStride = 69, kFirstFrame = 27;
  SAGITTA_CHECK(harmonics >= 1 && 2 * harmonics < kStride, "harmonics", harmonics);
  SAGITTA_CHECK(g.tau_s.size() == 44, "Winter A.5 stance frames 27..70 expected");
  WinterGrf p = g;
  const std::array<std::vector<double>*, 2> out_columns = {&p.fx_n, &p.fy_n};
  const std::array<const std::vector<double>*, 2> in_columns = {&g.fx_n, &g.fy_n};
  for (int c = 0; c < 2; ++c) {
    std::vector<double> x(kStride, 0.0);
    for (std::size_t i = 0; i + 1 < g.tau_s.size(); ++i) x[kFirstFrame - 1 + i] = (*in_columns[c])[i];  // frames 27..69
    // Uniform samples over one period: the truncated DFT is the least-squares Fourier fit.
    std::vector<double> a(harmonics + 1, 0.0), b(harmonics + 1, 0.0);
    for (int j = 0; j < kStride; ++j) a[0] += x[j] / kStride;
    for (int k = 1; k <= harmonics; ++k) {
      for (int j = 0; j < kStride; ++j) {
        const double w = 2.0 * M_PI * k * j / kStride;
        a[k] += 2.0 / kStride * x[j] * std::cos(w);
        b[k] += 2.0 / kStride * x[j] * std::sin(w);
      }
    }
    for (std::size_t i = 1; i + 1 < g.tau_s.size(); ++i) {  // frames 28..69: the loaded samples
      const int j = kFirstFrame - 1 + static_cast<int>(i);
      double v = a[0];
      for (int k = 1; k <= harmonics; ++k) {
        const double w = 2.0 * M_PI * k * j / kStride;
        v += a[k] * std::cos(w) + b[k] * std::sin(w);
      }
      (*out_columns[c])[i] = c == 1 ? std::max(v, 0.0) : v;
    }
  }
  return p;
}

TimeSeries MakePlateForces(const Walk& walk, const ForcesOptions& options) {
  options.Check();
  const GaitModel& model = walk.model();
  const WinterGrf measured = LoadWinterGrf(model.winter_dt_s());
  const WinterGrf g = options.match_motion_band ? ProjectOntoStrideHarmonics(measured, model.harmonics()) : measured;
  const int k = walk.plate_stride();
  const double T = model.period_s();
  const double shift_x = k * model.speed_mps() * T;
  const long n = static_cast<long>(std::ceil(options.duration_s * options.rate_hz - 1e-9));
  std::vector<double> time(n), fx(n), fy(n), cop(n);
  for (long i = 0; i < n; ++i) {
    const double t = i / options.rate_hz;
    const double tau_w = walk.Tau(t) - k * T;  // Winter's model time of this sample
    double rx = 0, ry = 0, cx = 0;
    if (tau_w <= g.tau_s.front()) {
      cx = g.cop_x_m.front();
    } else if (tau_w >= g.tau_s.back()) {
      cx = g.cop_x_m.back();
    } else {
      const auto it = std::upper_bound(g.tau_s.begin(), g.tau_s.end(), tau_w);
      const std::size_t j = static_cast<std::size_t>(it - g.tau_s.begin());
      const double a = (tau_w - g.tau_s[j - 1]) / (g.tau_s[j] - g.tau_s[j - 1]);
      rx = g.fx_n[j - 1] + a * (g.fx_n[j] - g.fx_n[j - 1]);
      ry = g.fy_n[j - 1] + a * (g.fy_n[j] - g.fy_n[j - 1]);
      cx = g.cop_x_m[j - 1] + a * (g.cop_x_m[j] - g.cop_x_m[j - 1]);
    }
    time[i] = t;
    fx[i] = walk.Mirror() * rx * options.force_scale;
    fy[i] = ry * options.force_scale;
    cop[i] = walk.LabX(cx + shift_x);
  }
  TimeSeries ts(time);
  ts.AddColumn("fx_N", fx);
  ts.AddColumn("fy_N", fy);
  ts.AddColumn("cop_x_m", cop);
  return ts;
}

}  // namespace sagitta::synth
