#include "dynamics/input_checks.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "core/record_checks.h"
#include "core/statistics.h"

namespace sagitta::dynamics {
namespace {

constexpr double kG = 9.81;

// Nearest-row value of `col` at time t (NaN outside the table).
double At(const std::vector<double>& time, const std::vector<double>& col, double t) {
  if (time.empty() || t < time.front() || t > time.back()) return std::nan("");
  const auto it = std::lower_bound(time.begin(), time.end(), t);
  std::size_t i = static_cast<std::size_t>(it - time.begin());
  if (i > 0 && (i == time.size() || t - time[i - 1] < time[i] - t)) --i;
  return col[i];
}

}  // namespace

void CheckForceRecord(const ForceRecord& forces, const std::string& forces_source, const ForceOptions& options) {
  const TimeBase rate = CheckTimeBase(forces.time_s, forces_source, kForceRates);
  if (options.cutoff_hz > 0) CheckCutoff(options.cutoff_hz, rate, "--force-cutoff", forces_source);
}

std::vector<std::string> CheckDynamicsInputs(const ForceRecord& forces, const KinematicsResult& kin,
                                             const Subject& subject, const ForceOptions& options,
                                             const std::string& subject_source, const std::string& kinematics_source) {
  CheckSubjectMatchesKinematics(subject, subject_source, kin, kinematics_source);
  return CheckForcesPlausible(forces, kin, subject, options);
}

std::vector<std::string> CheckForcesPlausible(const ForceRecord& f, const KinematicsResult& kin,
                                              const Subject& subject, const ForceOptions& o) {
  std::vector<std::string> warnings;
  const std::size_t n = f.time_s.size();
  if (n == 0) return warnings;
  const double bw = subject.mass_kg * kG;

  // Sign and magnitude of the vertical force in contact.
  std::vector<double> contact;
  double peak = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(f.fy_N[i]) >= o.contact_threshold_N) contact.push_back(f.fy_N[i]);
    peak = std::max(peak, std::abs(f.fy_N[i]));
  }
  if (!contact.empty()) {
    const double med = UpperMedian(contact);
    if (med < 0) {
      throw InputError(Cat(f.source, ": column 'fy_N': negative in contact (median ", med,
                           " N): the vertical ground force on the foot is positive (lab y up); sign flipped?"));
    }
    if (peak > 4.0 * bw || peak < 0.3 * bw) {
      throw InputError(Cat(f.source, ": column 'fy_N': peak ", peak, " N is ", peak / bw, " x the body weight of ",
                           subject.mass_kg, " kg (walking: about 1.0-1.5); another unit or another subject?"));
    }
  }
  // COP units.
  for (const auto* col : {&f.cop_x_m, &f.cop_y_m}) {
    for (std::size_t i = 0; i < col->size(); ++i) {
      if (std::isfinite((*col)[i]) && std::abs((*col)[i]) > 50.0 && std::abs(f.fy_N[i]) >= o.contact_threshold_N) {
        throw InputError(Cat(f.source, ":", i + 2, ": column '", col == &f.cop_x_m ? "cop_x_m" : "cop_y_m", "': ",
                             (*col)[i], " m from the origin: the COP must be in metres (millimetres?)"));
      }
    }
  }
  // Overlap with the kinematics (kinematics' clock).
  const double t0 = f.time_s.front() + o.time_offset_s, t1 = f.time_s.back() + o.time_offset_s;
  if (!kin.time_s.empty()) {
    const double k0 = kin.time_s.front(), k1 = kin.time_s.back();
    const double cover = std::max(0.0, std::min(t1, k1) - std::max(t0, k0));
    if (cover <= 0.0) {
      throw InputError(Cat(f.source, ": column 'time_s': no overlap with the kinematics: forces cover ", t0, "..",
                           t1, " s, kinematics ", k0, "..", k1, " s (--force-time-offset?)"));
    }
    if (k1 > k0 && cover < 0.9 * (k1 - k0)) {
      warnings.push_back(Cat(f.source, ": the forces cover ", cover, " s of the kinematics' ", k1 - k0,
                             " s (", t0, "..", t1, " s vs ", k0, "..", k1, " s): loads are zero outside"));
    }
  }
  // COP near the foot (walking frame), in contact, at the kinematic times.
  const LandmarkTable& lm = kin.landmarks_m;
  const bool mirror = kin.walking_direction == "right_to_left";
  if (lm.Present(Landmark::kHeel) || lm.Present(Landmark::kMetatarsal) || lm.Present(Landmark::kMalleolus)) {
    std::vector<double> dist;
    for (std::size_t r = 0; r < lm.rows(); ++r) {
      const double t = lm.time_s[r] - o.time_offset_s;  // on the forces' clock
      const double fy = At(f.time_s, f.fy_N, t);
      if (!(std::abs(fy) >= o.contact_threshold_N)) continue;
      double cop = At(f.time_s, f.cop_x_m, t);
      if (!std::isfinite(cop)) continue;
      cop += o.plate_offset_x_m;
      if (mirror) cop = -cop;
      double lo = INFINITY, hi = -INFINITY;
      for (Landmark l : {Landmark::kHeel, Landmark::kMetatarsal, Landmark::kMalleolus}) {
        if (!lm.Present(l)) continue;
        const double x = lm.x[LandmarkIndex(l)][r];
        if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
      }
      if (lo > hi) continue;
      dist.push_back(cop < lo ? lo - cop : (cop > hi ? cop - hi : 0.0));
    }
    if (!dist.empty()) {
      const double d = UpperMedian(dist);
      if (d > 1.0) {
        throw InputError(Cat(f.source, ": column 'cop_x_m': the COP is ", d,
                             " m from the foot in contact (median): wrong --plate-offset, another trial, or not metres?"));
      }
      if (d > 0.35) {
        warnings.push_back(Cat(f.source, ": the COP is ", d, " m from the near foot in contact (median): "
                               "the other foot on the plate, or a wrong --plate-offset?"));
      }
    }
  }
  return warnings;
}

void CheckSubjectMatchesKinematics(const Subject& subject, const std::string& subject_source,
                                   const KinematicsResult& kin, const std::string& kinematics_dir) {
  // Mass fractions shared by both Winter tables (anthropometry.h): thigh 0.100, ½HAT 0.339.
  const std::pair<const char*, double> fractions[] = {{"thigh", 0.100}, {"hat", 0.339}, {"far_thigh", 0.100}};
  for (const auto& [name, fraction] : fractions) {
    const auto it = kin.model.find(name);
    if (it == kin.model.end()) continue;
    const SegmentModel& m = it->second;
    if (m.source.find("winter") == std::string::npos || m.source.find("mass_kg") != std::string::npos) continue;
    if (!(m.mass_kg > 0)) continue;
    const double implied = m.mass_kg / fraction;
    if (std::abs(implied - subject.mass_kg) > 0.03 * subject.mass_kg) {
      throw InputError(Cat(subject_source, ": field 'mass_kg' = ", subject.mass_kg, " but the kinematics in ",
                           kinematics_dir, " were scaled for ", implied, " kg (", name, " ", m.mass_kg,
                           " kg); use the subject file the kinematics used"));
    }
    return;
  }
}

void CheckKinematicsDirConsistent(const std::filesystem::path& dir) {
  const std::filesystem::path jp = dir / "kinematics.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(jp, ec)) return;  // the reader names the missing file
  const nlohmann::json j = ReadJsonFile(jp);
  if (!j.contains("frames") || !j["frames"].is_number_integer()) return;
  const long long frames = j["frames"].get<long long>();
  const double rate = j.value("sample_rate_hz", 0.0);
  std::optional<std::pair<double, double>> span;
  for (const char* name : {"landmarks_m.csv", "segments.csv", "angles.csv"}) {
    const std::filesystem::path p = dir / name;
    if (!std::filesystem::is_regular_file(p, ec)) continue;
    CsvReadOptions opt;
    opt.keep_column = [](const std::string&) { return false; };  // the time column is enough
    const TimeSeries ts = ReadTimeSeriesCsv(p, opt);
    if (static_cast<long long>(ts.rows()) != frames) {
      throw InputError(Cat(p.string(), ": ", ts.rows(), " rows but ", jp.string(), " says ", frames,
                           " frames: the files of this kinematics directory come from different runs"));
    }
    if (ts.rows() >= 2 && rate > 0) {
      const double file_rate = static_cast<double>(ts.rows() - 1) / (ts.time_s().back() - ts.time_s().front());
      if (std::abs(file_rate - rate) > 0.01 * rate) {
        throw InputError(Cat(p.string(), ": sampled at ", file_rate, " Hz but ", jp.string(), " says ", rate,
                             " Hz: the files of this kinematics directory come from different runs"));
      }
    }
    const std::pair<double, double> s{ts.time_s().front(), ts.time_s().back()};
    if (span && (std::abs(span->first - s.first) > 1e-6 || std::abs(span->second - s.second) > 1e-6)) {
      throw InputError(Cat(p.string(), ": times ", s.first, "..", s.second, " s differ from the other files' ",
                           span->first, "..", span->second, " s: the files come from different runs"));
    }
    span = s;
  }
}

}  // namespace sagitta::dynamics
