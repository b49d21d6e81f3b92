// Test / benchmark support (not part of the library API): a walking-like motion of the biomodel
// generated from known segment constants and smooth periodic joint angles, and skin-motion-like
// marker noise. Deterministic for a given seed.
#pragma once

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Core>

#include "core/landmark_table.h"
#include "kinematics/biomodel.h"

namespace sagitta::testing {

struct SyntheticGaitOptions {
  double duration_s = 10.0;
  double rate_hz = 25.0;
  double cycle_s = 1.1;          // gait cycle
  double speed_mps = 1.3;
  double white_sigma_m = 0.004;  // per-frame white noise per coordinate
  double artefact_amp_m = 0.005; // slow sinusoidal skin artefact amplitude per coordinate
  double artefact_hz = 0.37;     // its frequency: slow, not locked to the 0.91 Hz gait (see tests)
  unsigned seed = 7;
};

struct SyntheticGait {
  Model truth;               // the generating model (its geometry is the truth)
  Eigen::MatrixXd q;         // nq x frames, true configurations
  LandmarkTable clean_near;  // true landmarks (m)
  LandmarkTable clean_far;   // far leg, rows() == 0 without it
  LandmarkTable noisy_near;  // with noise
  LandmarkTable noisy_far;
};

// Joint angles (rad) of a smooth periodic gait model at cycle phase p in [0, 1): shapes like
// Winter's normal-gait curves (hip ~ -10..+25 deg, knee two bumps ~ 5..65 deg, ankle ~ -15..+10).
inline JointAngles GaitJointAngles(double p) {
  const double w = 2.0 * std::numbers::pi * p;
  const double deg = std::numbers::pi / 180.0;
  JointAngles j;
  j.hip_flexion = (8.0 + 17.0 * std::cos(w) + 2.0 * std::sin(2.0 * w)) * deg;
  j.knee_flexion = (24.0 + 20.0 * std::cos(w - 4.0) + 9.0 * std::cos(2.0 * w - 1.5)) * deg;
  j.ankle_dorsiflexion = (-2.0 + 8.0 * std::sin(w - 0.9) + 4.0 * std::sin(2.0 * w + 0.5)) * deg;
  return j;
}

inline LandmarkTable MakeTable(std::size_t n, const std::vector<double>& t) {
  LandmarkTable table;
  table.unit = "m";
  table.time_s = t;
  for (std::size_t i = 0; i < n; ++i) table.frame.push_back(static_cast<long long>(i));
  return table;
}

inline SyntheticGait MakeSyntheticGait(const Geometry& geometry, bool with_far_leg,
                                       const SyntheticGaitOptions& o) {
  SyntheticGait s;
  s.truth = Model(with_far_leg, geometry);
  const auto n = static_cast<std::size_t>(std::lround(o.duration_s * o.rate_hz));
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) / o.rate_hz;
  s.q.resize(s.truth.nq(), static_cast<Eigen::Index>(n));
  s.clean_near = s.noisy_near = MakeTable(n, t);
  if (with_far_leg) s.clean_far = s.noisy_far = MakeTable(n, t);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  const int np = s.truth.num_points();
  std::vector<double> art_phase(2 * np);
  for (double& ph : art_phase) ph = phase(rng);
  for (int k = 0; k < kNumLandmarks; ++k) {
    for (LandmarkTable* tab : {&s.clean_near, &s.noisy_near}) {
      tab->x[k].assign(n, 0.0);
      tab->y[k].assign(n, 0.0);
    }
    if (with_far_leg && k >= 2) {
      for (LandmarkTable* tab : {&s.clean_far, &s.noisy_far}) {
        tab->x[k].assign(n, 0.0);
        tab->y[k].assign(n, 0.0);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double p = std::fmod(t[i] / o.cycle_s, 1.0);
    const double th_hat = (88.0 + 2.0 * std::sin(4.0 * std::numbers::pi * p)) *
                          std::numbers::pi / 180.0;
    const Eigen::VectorXd qi = QFromJointAngles(
        s.truth, 0.2 + o.speed_mps * t[i], 0.90 + 0.02 * std::cos(4.0 * std::numbers::pi * p),
        th_hat, GaitJointAngles(p), GaitJointAngles(std::fmod(p + 0.5, 1.0)));
    s.q.col(static_cast<Eigen::Index>(i)) = qi;
    const Eigen::Matrix2Xd pts = ForwardKinematics(s.truth, qi);
    for (int k = 0; k < np; ++k) {
      const double nx = o.white_sigma_m * gauss(rng) +
                        o.artefact_amp_m * std::sin(2.0 * std::numbers::pi * o.artefact_hz * t[i] +
                                                    art_phase[2 * k]);
      const double ny = o.white_sigma_m * gauss(rng) +
                        o.artefact_amp_m * std::sin(2.0 * std::numbers::pi * o.artefact_hz * t[i] +
                                                    art_phase[2 * k + 1]);
      // Points 0..5 are the near landmarks; 6..9 the far condyle, malleolus, heel, metatarsal.
      const bool is_far = k >= kNumLandmarks;
      const int slot = is_far ? k - kNumLandmarks + 2 : k;
      LandmarkTable& clean = is_far ? s.clean_far : s.clean_near;
      LandmarkTable& noisy = is_far ? s.noisy_far : s.noisy_near;
      clean.x[slot][i] = pts(0, k);
      clean.y[slot][i] = pts(1, k);
      noisy.x[slot][i] = pts(0, k) + nx;
      noisy.y[slot][i] = pts(1, k) + ny;
    }
  }
  return s;
}

// RMS over all present (finite in both) landmark coordinates pairs of |a - b| (m).
inline double LandmarkRms(const LandmarkTable& a, const LandmarkTable& b) {
  double sq = 0.0;
  int count = 0;
  for (int k = 0; k < kNumLandmarks; ++k) {
    if (a.x[k].empty() || b.x[k].empty()) continue;
    for (std::size_t i = 0; i < a.rows(); ++i) {
      const double dx = a.x[k][i] - b.x[k][i], dy = a.y[k][i] - b.y[k][i];
      if (!std::isfinite(dx) || !std::isfinite(dy)) continue;
      sq += dx * dx + dy * dy;
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sq / count) : std::nan("");
}

}  // namespace sagitta::testing
