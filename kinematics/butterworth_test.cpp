#include "kinematics/butterworth.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"

namespace sagitta {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> Sine(double f, double fs, double seconds, double amp = 1.0, double phase = 0.0) {
  std::vector<double> x(static_cast<std::size_t>(seconds * fs));
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = amp * std::sin(2 * kPi * f * i / fs + phase);
  return x;
}

// Least-squares amplitude and phase of a sinusoid at f over samples [lo, hi).
std::pair<double, double> FitSine(const std::vector<double>& x, double f, double fs, std::size_t lo,
                                  std::size_t hi) {
  double ss = 0, sc = 0, cc = 0, xs = 0, xc = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    const double s = std::sin(2 * kPi * f * i / fs), c = std::cos(2 * kPi * f * i / fs);
    ss += s * s;
    cc += c * c;
    sc += s * c;
    xs += x[i] * s;
    xc += x[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (xs * cc - xc * sc) / det;  // sin coefficient
  const double b = (xc * ss - xs * sc) / det;  // cos coefficient
  return {std::hypot(a, b), std::atan2(b, a)};
}

// The double pass is -3.01 dB (1/sqrt 2) at the requested cut-off, for several cut-off / rate
// pairs including high fc/fs where an uncorrected or pre-warp-free design is visibly off.
TEST(Butterworth, MinusThreeDecibelsAtRequestedCutoff) {
  for (const auto& [fc, fs] : {std::pair{6.0, 100.0}, {6.0, 69.95}, {4.0, 25.0}, {10.0, 25.0}, {2.0, 1000.0}}) {
    const std::vector<double> x = Sine(fc, fs, 60.0);
    ButterworthOptions o;
    o.cutoff_hz = fc;
    const std::vector<double> y = ButterworthFiltFilt(x, fs, o);
    const auto [amp, phase] = FitSine(y, fc, fs, x.size() / 4, 3 * x.size() / 4);
    const double db = 20 * std::log10(amp);
    EXPECT_NEAR(db, -3.0103, 0.1) << "fc=" << fc << " fs=" << fs;
    EXPECT_NEAR(phase, 0.0, 1e-3) << "fc=" << fc << " fs=" << fs;
  }
}

TEST(Butterworth, QuarterCutoffPassesWithoutPhaseShift) {
  for (const auto& [fc, fs] : {std::pair{6.0, 100.0}, {6.0, 69.95}, {4.0, 25.0}}) {
    const double f = fc / 4;
    const std::vector<double> x = Sine(f, fs, 60.0, 1.0, 0.3);
    ButterworthOptions o;
    o.cutoff_hz = fc;
    const std::vector<double> y = ButterworthFiltFilt(x, fs, o);
    const auto [amp_in, ph_in] = FitSine(x, f, fs, x.size() / 4, 3 * x.size() / 4);
    const auto [amp, ph] = FitSine(y, f, fs, x.size() / 4, 3 * x.size() / 4);
    EXPECT_LT(std::abs(amp / amp_in - 1.0), 0.005) << "fc=" << fc << " fs=" << fs;
    EXPECT_NEAR(ph - ph_in, 0.0, 1e-4) << "fc=" << fc << " fs=" << fs;
    // Zero lag sample by sample, away from the ends: the peak of y is at the peak of x.
    double max_err = 0;
    for (std::size_t i = x.size() / 4; i < 3 * x.size() / 4; ++i) max_err = std::max(max_err, std::abs(y[i] - amp / amp_in * x[i]));
    EXPECT_LT(max_err, 1e-4);
  }
}

// double_pass_correction = false: the single pass is -3 dB at the given cut-off, so the double
// pass is -6.02 dB there (|H|^2 = 1/2) and -3 dB at the corrected point, where the same tan()
// pre-warping puts it: fs/pi atan(0.802 tan(pi fc/fs)) (4.86 Hz for Winter's 6 Hz at 69.95 Hz).
TEST(Butterworth, UncorrectedDesignIsMinusSixDecibelsAtItsCutoff) {
  for (const auto& [fc, fs] : {std::pair{6.0, 69.95}, {6.0, 100.0}, {4.0, 25.0}}) {
    ButterworthOptions o;
    o.cutoff_hz = fc;
    o.double_pass_correction = false;
    const std::vector<double> x = Sine(fc, fs, 60.0);
    const auto [amp, phase] = FitSine(ButterworthFiltFilt(x, fs, o), fc, fs, x.size() / 4, 3 * x.size() / 4);
    EXPECT_NEAR(20 * std::log10(amp), -6.0206, 0.1) << "fc=" << fc << " fs=" << fs;
    EXPECT_NEAR(phase, 0.0, 1e-3);
    const double f3 = fs / kPi * std::atan(DoublePassCorrection(2, 2) * std::tan(kPi * fc / fs));
    const std::vector<double> x3 = Sine(f3, fs, 60.0);
    const auto [amp3, ph3] = FitSine(ButterworthFiltFilt(x3, fs, o), f3, fs, x3.size() / 4, 3 * x3.size() / 4);
    EXPECT_NEAR(20 * std::log10(amp3), -3.0103, 0.1) << "f3=" << f3;
    if (fc == 6.0 && fs == 69.95) {
      EXPECT_NEAR(f3, 4.86, 0.01);
    }
  }
}

TEST(Butterworth, CorrectionFactorIsWinters) { EXPECT_NEAR(DoublePassCorrection(2, 2), 0.802, 5e-4); }

// A quadratic trend plus a slow sinusoid: the quadratic-reflection padding keeps value and
// curvature at the ends (the double-pass Butterworth passes polynomials up to cubic exactly, so the
// only end error is the padding's); plain odd reflection zeroes the curvature at the ends.
TEST(Butterworth, EndsOfQuadraticTrendArePreserved) {
  const double fs = 100, fc = 6;
  std::vector<double> x(200);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = i / fs;
    x[i] = 0.3 + 1.2 * t + 2.5 * t * t;  // metres; acceleration 5 m/s^2
  }
  ButterworthOptions o;
  o.cutoff_hz = fc;
  o.pad = PadMode::kReflectOddQuadratic;
  const std::vector<double> q = ButterworthFiltFilt(x, fs, o);
  o.pad = PadMode::kReflectOdd;
  const std::vector<double> r = ButterworthFiltFilt(x, fs, o);
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, x.size() - 1}) {
    EXPECT_NEAR(q[i], x[i], 1e-6) << i;  // metres: far below any marker noise
  }
  // Second difference at the first samples (acceleration): exact with quadratic padding.
  const double acc_q = (q[0] - 2 * q[1] + q[2]) * fs * fs;
  const double acc_r = (r[0] - 2 * r[1] + r[2]) * fs * fs;
  EXPECT_NEAR(acc_q, 5.0, 1e-2);
  EXPECT_GT(std::abs(acc_r - 5.0), 1.0);  // plain odd reflection: visibly wrong at the end
}

// A short gait-like trial (1.5 s at 70 Hz: trend + two harmonics well below the cut-off): the
// default linear-prediction padding keeps the end samples' value and acceleration, where odd
// reflection forces the acceleration toward 0 at the ends.
TEST(Butterworth, PredictionPaddingKeepsEndAccelerations) {
  const double fs = 70, fc = 6;
  const double w1 = 2 * kPi * 0.9, w2 = 2 * kPi * 1.8;
  std::vector<double> x(106), acc(106);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = i / fs;
    x[i] = 0.5 + 1.3 * t + 0.10 * std::sin(w1 * t + 0.4) + 0.03 * std::sin(w2 * t + 1.0);
    acc[i] = -0.10 * w1 * w1 * std::sin(w1 * t + 0.4) - 0.03 * w2 * w2 * std::sin(w2 * t + 1.0);
  }
  ButterworthOptions o;
  o.cutoff_hz = fc;
  const std::vector<double> p = ButterworthFiltFilt(x, fs, o);
  o.pad = PadMode::kReflectOdd;
  const std::vector<double> r = ButterworthFiltFilt(x, fs, o);
  auto acc_at = [&](const std::vector<double>& y, std::size_t i) { return (y[i - 1] - 2 * y[i] + y[i + 1]) * fs * fs; };
  const double amp = 0.10 * w1 * w1 + 0.03 * w2 * w2;  // peak acceleration, m/s^2
  for (std::size_t i : {std::size_t{1}, x.size() - 2}) {
    // The filter itself attenuates these harmonics by < 1%; the rest is the padding's.
    EXPECT_NEAR(p[i], x[i], 5e-4) << i;
    EXPECT_LT(std::abs(acc_at(p, i) - acc[i]), 0.05 * amp) << i;
    EXPECT_GT(std::abs(acc_at(r, i) - acc[i]), 2 * std::abs(acc_at(p, i) - acc[i])) << i;
  }
  for (std::size_t i : {std::size_t{0}, x.size() - 1}) EXPECT_NEAR(p[i], x[i], 5e-4) << i;
}

TEST(Butterworth, GapsAreNeverCrossed) {
  const double fs = 100;
  std::vector<double> x(300, 0.0);
  for (std::size_t i = 150; i < 300; ++i) x[i] = 10.0;  // a step hidden in a gap
  for (std::size_t i = 140; i < 160; ++i) x[i] = std::nan("");
  x[200] = std::nan("");
  x[202] = std::nan("");  // a 1-sample run at 201: too short
  ButterworthOptions o;
  o.cutoff_hz = 5;
  FilterReport rep;
  const std::vector<double> y = ButterworthFiltFilt(x, fs, o, &rep);
  for (std::size_t i = 0; i < 140; ++i) ASSERT_NEAR(y[i], 0.0, 1e-12) << i;
  for (std::size_t i = 160; i < 200; ++i) ASSERT_NEAR(y[i], 10.0, 1e-9) << i;
  for (std::size_t i = 140; i < 160; ++i) EXPECT_TRUE(std::isnan(y[i]));
  EXPECT_TRUE(std::isnan(y[201]));
  EXPECT_EQ(rep.runs, 3);
  EXPECT_EQ(rep.short_runs, 1);
  EXPECT_EQ(rep.dropped_samples, 1u);
}

TEST(Butterworth, NyquistAndOptionErrorsNameTheValues) {
  const std::vector<double> x(100, 1.0);
  ButterworthOptions o;
  o.cutoff_hz = 13;
  try {
    ButterworthFiltFilt(x, 25.0, o);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("13"), std::string::npos) << m;
    EXPECT_NE(m.find("25"), std::string::npos) << m;
    EXPECT_NE(m.find("Nyquist"), std::string::npos) << m;
  }
  o.cutoff_hz = -1;
  EXPECT_THROW(ButterworthFiltFilt(x, 25.0, o), InputError);
}

// A signal of known bandwidth (harmonics of 0.9 Hz up to `band` Hz, amplitudes falling like 1/k^2
// as in gait trajectories) plus white noise of known RMS sigma. Winter's criterion picks the
// cut-off where the residual R(fc) equals the noise residual a, which the method estimates from the
// tail; "expected" is that crossing with the TRUE sigma in place of the estimate, i.e. where
// RMS(noisy - filtered) = sigma. For the record the test also prints the truth-optimal cut-off
// (minimum RMS error against the clean signal), which with this gentle 2nd-order roll-off lies
// higher, and what Winter's straight-line tail gives.
TEST(ResidualAnalysis, PicksCutoffWithinOneHertzOfTheTrueNoiseCrossing) {
  struct Case {
    double fs, band, noise;
  };
  for (const Case& c : {Case{100.0, 6.0, 0.002}, Case{69.95, 5.0, 0.003}, Case{200.0, 8.0, 0.001},
                        Case{25.0, 4.0, 0.002}}) {
    std::mt19937 rng(7);
    std::normal_distribution<double> nd(0.0, c.noise);
    std::uniform_real_distribution<double> ud(0.0, 2 * kPi);
    const std::size_t n = static_cast<std::size_t>(10.0 * c.fs);
    std::vector<double> clean(n, 0.0), noisy(n);
    for (int k = 1; 0.9 * k <= c.band; ++k) {
      const double f = 0.9 * k, amp = 0.3 / (k * k), ph = ud(rng);
      for (std::size_t i = 0; i < n; ++i) clean[i] += amp * std::sin(2 * kPi * f * i / c.fs + ph);
    }
    for (std::size_t i = 0; i < n; ++i) noisy[i] = clean[i] + nd(rng);
    ResidualAnalysisOptions ro;
    const ResidualAnalysisResult r = ResidualAnalysis(noisy, c.fs, ro);
    ASSERT_EQ(r.residual.size(), r.cutoff_hz.size());
    EXPECT_FALSE(r.clamped);
    EXPECT_NEAR(r.noise_residual, c.noise, 0.15 * c.noise);  // a estimates the noise RMS
    auto rms = [&](const std::vector<double>& a, const std::vector<double>& b) {
      double ss = 0;
      for (std::size_t i = 0; i < n; ++i) ss += (a[i] - b[i]) * (a[i] - b[i]);
      return std::sqrt(ss / n);
    };
    double expected = 0, best_fc = 0, best_err = 1e9;
    for (std::size_t k = 1; k < r.cutoff_hz.size() && expected == 0; ++k) {
      if (r.residual[k - 1] > c.noise && r.residual[k] <= c.noise) {
        expected = r.cutoff_hz[k - 1] + (r.residual[k - 1] - c.noise) / (r.residual[k - 1] - r.residual[k]) *
                                            (r.cutoff_hz[k] - r.cutoff_hz[k - 1]);
      }
    }
    for (double fc : r.cutoff_hz) {
      ButterworthOptions o;
      o.cutoff_hz = fc;
      const double err = rms(ButterworthFiltFilt(noisy, c.fs, o), clean);
      if (err < best_err) {
        best_err = err;
        best_fc = fc;
      }
    }
    ro.tail_model = ResidualTailModel::kStraightLine;
    const ResidualAnalysisResult line = ResidualAnalysis(noisy, c.fs, ro);
    std::printf("fs %.2f Hz, band %.1f Hz, noise %.4f: chosen %.2f Hz (a=%.5f), expected %.2f Hz; "
                "straight-line tail %.2f Hz (a=%.5f); truth-optimal %.2f Hz\n",
                c.fs, c.band, c.noise, r.chosen_cutoff_hz, r.noise_residual, expected,
                line.chosen_cutoff_hz, line.noise_residual, best_fc);
    ASSERT_GT(expected, 0.0);
    EXPECT_NEAR(r.chosen_cutoff_hz, expected, 1.0);
  }
}

}  // namespace
}  // namespace sagitta
