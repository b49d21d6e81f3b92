// Test support (header-only, tests only): Winter's Appendix A tables from testdata/winter and the
// agreement figures used against them.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "core/subject.h"
#include "core/time_series.h"
#include "dynamics/chain.h"
#include "dynamics/forces.h"

namespace sagitta::dynamics::testdata {

inline std::string WinterPath(const std::string& file) {
  return std::string(SAGITTA_TESTDATA_DIR) + "/winter/" + file;
}

// A flat Winter table (one header line; the `state` column holds text).
inline TimeSeries ReadWinter(const std::string& file) {
  CsvReadOptions o;
  o.text_suffixes = {"state"};
  return ReadTimeSeriesCsv(WinterPath(file), o);
}

// wn35b.txt (BMC's smoothed copy with all 8 markers, metres): columns time then x,y of
// ribcage, hip, knee (femoral epicondyle), fibula, ankle, heel, met5, toe.
struct Wn35b {
  std::vector<double> t;
  std::vector<std::vector<double>> xy;  // [row][16]
};
inline Wn35b ReadWn35b() {
  std::ifstream in(WinterPath("wn35b.txt"));
  SAGITTA_CHECK(in.good(), "cannot open wn35b.txt");
  Wn35b w;
  std::string line;
  for (int i = 0; i < 3; ++i) std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    double t;
    if (!(ss >> t)) continue;
    std::vector<double> row(16);
    for (double& v : row) ss >> v;
    w.t.push_back(t);
    w.xy.push_back(row);
  }
  return w;
}

struct Agreement {
  double r = 0.0;         // Pearson correlation
  double rms = 0.0;       // RMS difference, units of the curve
  double peak = 0.0;      // max |reference|
  double rms_frac() const { return peak > 0 ? rms / peak : 0.0; }
};

inline Agreement Compare(const std::vector<double>& got, const std::vector<double>& ref) {
  SAGITTA_CHECK(got.size() == ref.size() && !got.empty());
  const double n = static_cast<double>(got.size());
  double mg = 0, mr = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    mg += got[i] / n;
    mr += ref[i] / n;
  }
  double sgg = 0, srr = 0, sgr = 0, se = 0, peak = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    sgg += (got[i] - mg) * (got[i] - mg);
    srr += (ref[i] - mr) * (ref[i] - mr);
    sgr += (got[i] - mg) * (ref[i] - mr);
    se += (got[i] - ref[i]) * (got[i] - ref[i]);
    peak = std::max(peak, std::abs(ref[i]));
  }
  Agreement a;
  a.r = sgr / std::sqrt(sgg * srr);
  a.rms = std::sqrt(se / n);
  a.peak = peak;
  return a;
}

// Winter's subject: 56.7 kg, and per segment the moments of inertia that close his own moment
// balances (README_upstream.txt); masses and CM fractions come from the kinematics' table
// (kWinterAppendixA).
inline constexpr double kWinterMassKg = 56.7;

inline Subject WinterSubject() {
  Subject s;
  s.mass_kg = kWinterMassKg;
  auto seg = [](const char* p, const char* d, double inertia) {
    SegmentParameters sp;
    sp.proximal = p;
    sp.distal = d;
    sp.inertia_kgm2 = inertia;
    return sp;
  };
  s.segments["foot"] = seg("malleolus", "metatarsal", 0.00279);
  s.segments["leg"] = seg("condyle", "malleolus", 0.0350);
  s.segments["thigh"] = seg("trochanter", "condyle", 0.0535);
  return s;
}

// Table A.5's force-plate GRF and COP as a forces record (lab frame, no free moment).
inline ForceRecord WinterForceRecord() {
  const TimeSeries a5 = ReadWinter("winter_A5_reaction_forces_moments_grf.flat.csv");
  ForceRecord f;
  f.source = "winter_A5";
  f.time_s = a5.time_s();
  f.fx_N = a5.Column("foot_ground_Rx_N");
  f.fy_N = a5.Column("foot_ground_Ry_N");
  f.cop_x_m = a5.Column("foot_ground_copx_m");
  f.cop_y_m.assign(f.time_s.size(), 0.0);
  f.free_moment_Nm.assign(f.time_s.size(), 0.0);
  return f;
}

// Winter's A.3 segment kinematics (foot, leg, thigh and optionally the ½HAT), joints from A.2,
// A.5's GRF/COP. Masses 0.014/0.047/0.100/0.339 × 56.7 kg (Winter's appendix; the ½HAT is half
// of HAT 0.678), the inertias that close Winter's moment balances (README_upstream.txt) and the
// paper's Table 1 for the ½HAT (1.039 kg·m²).
inline ChainInput WinterA3Chain(bool with_hat) {
  const TimeSeries a2 = ReadWinter("winter_A2_filtered_marker_kinematics.flat.csv");
  const TimeSeries a3 = ReadWinter("winter_A3_segment_linear_angular_kinematics.flat.csv");
  const TimeSeries a5 = ReadWinter("winter_A5_reaction_forces_moments_grf.flat.csv");
  ChainInput in;
  in.time_s = a3.time_s();
  const std::size_t n = in.time_s.size();
  struct Def {
    const char* name;
    const char* a3;
    double mass, inertia;
    const char* proximal;  // A.2 marker of the proximal joint (for the ½HAT: the hip)
  };
  std::vector<Def> defs = {{"foot", "foot", 0.014 * kWinterMassKg, 0.00279, "ankle_lat_malleolus"},
                           {"leg", "leg", 0.047 * kWinterMassKg, 0.0350, "knee_lat_femoral_epicondyle"},
                           {"thigh", "thigh", 0.100 * kWinterMassKg, 0.0535, "hip_greater_trochanter"}};
  if (with_hat) defs.push_back({"hat", "halfHAT", 0.339 * kWinterMassKg, 1.039, "hip_greater_trochanter"});
  for (const Def& d : defs) {
    SegmentTrack s;
    s.name = d.name;
    s.mass_kg = d.mass;
    s.inertia_kgm2 = d.inertia;
    const std::string p = d.a3;
    for (std::size_t i = 0; i < n; ++i) {
      SegmentState f;
      f.com = {a3.Column(p + "_com_x_m")[i], a3.Column(p + "_com_y_m")[i]};
      f.com_vel = {a3.Column(p + "_com_vx_mps")[i], a3.Column(p + "_com_vy_mps")[i]};
      f.com_acc = {a3.Column(p + "_com_ax_mps2")[i], a3.Column(p + "_com_ay_mps2")[i]};
      f.angle = a3.Column(p + "_theta_deg")[i] * std::numbers::pi / 180.0;
      f.omega = a3.Column(p + "_omega_radps")[i];
      f.alpha = a3.Column(p + "_alpha_radps2")[i];
      const std::string m = d.proximal;
      const Vec2 joint(a2.Column(m + "_x_m")[i], a2.Column(m + "_y_m")[i]);
      f.proximal = joint;
      f.distal = f.com;
      if (std::string(d.name) == "hat") f.distal = joint, f.proximal = f.com;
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

}  // namespace sagitta::dynamics::testdata
