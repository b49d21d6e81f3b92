// KinematicsResult <-> files (docs/kinematics.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "kinematics/kinematics.h"

namespace sagitta {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

int SegmentOrder(const std::string& name) {
  static const std::vector<std::string> order = {"hat", "thigh", "leg", "foot", "far_thigh", "far_leg", "far_foot"};
  const auto it = std::find(order.begin(), order.end(), name);
  return it == order.end() ? 100 : static_cast<int>(it - order.begin());
}

std::vector<std::string> Ordered(const std::map<std::string, SegmentModel>& model) {
  std::vector<std::string> names;
  for (const auto& [n, m] : model) names.push_back(n);
  std::stable_sort(names.begin(), names.end(),
                   [](const std::string& a, const std::string& b) { return SegmentOrder(a) < SegmentOrder(b); });
  return names;
}

std::vector<double> Scaled(const std::vector<double>& v, double s) {
  std::vector<double> o(v);
  for (double& x : o) x *= s;
  return o;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// JSON numbers: NaN -> null.
nlohmann::json J(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

const char* kJointNames[] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};

}  // namespace

void WriteKinematicsDir(const std::filesystem::path& dir, const KinematicsResult& r) {
  EnsureDirectory(dir);
  const std::size_t n = r.time_s.size();
  const std::vector<std::string> segs = Ordered(r.model);

  // landmarks_m.csv: the landmark contract, walking frame.
  WriteTimeSeriesCsv(dir / "landmarks_m.csv", LandmarkTableToTimeSeries(r.landmarks_m));

  // segments.csv
  {
    TimeSeries ts(r.time_s, r.frame);
    for (const std::string& s : segs) {
      const SegmentKinematics& k = r.segments.at(s);
      ts.AddColumn(s + "_angle_deg", Scaled(k.angle_rad, kRadToDeg));
      ts.AddColumn(s + "_omega_radps", k.omega_radps);
      ts.AddColumn(s + "_alpha_radps2", k.alpha_radps2);
      auto comp = [&](const std::vector<Eigen::Vector2d>& v, int c) {
        std::vector<double> o(n);
        for (std::size_t i = 0; i < n; ++i) o[i] = v[i](c);
        return o;
      };
      ts.AddColumn(s + "_com_x_m", comp(k.com_m, 0));
      ts.AddColumn(s + "_com_y_m", comp(k.com_m, 1));
      ts.AddColumn(s + "_com_vx_mps", comp(k.com_v_mps, 0));
      ts.AddColumn(s + "_com_vy_mps", comp(k.com_v_mps, 1));
      ts.AddColumn(s + "_com_ax_mps2", comp(k.com_a_mps2, 0));
      ts.AddColumn(s + "_com_ay_mps2", comp(k.com_a_mps2, 1));
    }
    WriteTimeSeriesCsv(dir / "segments.csv", ts);
  }

  // angles.csv
  {
    TimeSeries ts(r.time_s, r.frame);
    for (const char* j : kJointNames) {
      const auto it = r.joint_angles_rad.find(j);
      ts.AddColumn(std::string(j) + "_deg", it == r.joint_angles_rad.end() ? std::vector<double>(n, kNaN)
                                                                           : Scaled(it->second, kRadToDeg));
    }
    for (const std::string& s : segs) ts.AddColumn(s + "_angle_deg", Scaled(r.segments.at(s).angle_rad, kRadToDeg));
    WriteTimeSeriesCsv(dir / "angles.csv", ts);
  }

  // cycles.csv: keyed by percent (not a time series): percent, then <curve>_c<k> per cycle.
  {
    std::ostringstream os;
    os << "percent";
    std::vector<std::string> curve_names;
    if (!r.cycles.empty()) {
      for (const auto& [name, v] : r.cycles.front().curves_deg) curve_names.push_back(name);
    }
    for (std::size_t c = 0; c < r.cycles.size(); ++c) {
      for (const std::string& name : curve_names) os << ',' << "c" << (c + 1) << "_" << name;
    }
    os << '\n';
    const std::size_t points = r.cycles.empty() ? 0 : r.cycles.front().percent.size();
    for (std::size_t k = 0; k < points; ++k) {
      os << Num(r.cycles.front().percent[k]);
      for (const auto& cy : r.cycles) {
        for (const std::string& name : curve_names) os << ',' << Num(cy.curves_deg.at(name)[k]);
      }
      os << '\n';
    }
    AtomicWriteFile(dir / "cycles.csv", os.str());
  }

  // residuals.csv: keyed by cutoff_hz: per coordinate its residual and the tail model.
  {
    std::vector<const CoordinateFilterInfo*> ra;
    for (const auto& f : r.filters) {
      if (!f.residual.cutoff_hz.empty()) ra.push_back(&f);
    }
    std::ostringstream os;
    os << "cutoff_hz";
    for (const auto* f : ra) os << ',' << f->column << "_residual," << f->column << "_tail_fit";
    os << '\n';
    if (!ra.empty()) {
      const std::vector<double>& fc = ra.front()->residual.cutoff_hz;
      for (std::size_t k = 0; k < fc.size(); ++k) {
        os << Num(fc[k]);
        for (const auto* f : ra) {
          const bool ok = k < f->residual.residual.size();
          os << ',' << (ok ? Num(f->residual.residual[k]) : "") << ','
             << (ok && k < f->residual.tail_fit.size() ? Num(f->residual.tail_fit[k]) : "");
        }
        os << '\n';
      }
    }
    AtomicWriteFile(dir / "residuals.csv", os.str());
  }

  // kinematics.json
  nlohmann::json j;
  j["frames"] = n;
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["walking_direction"] = r.walking_direction;
  j["consistent_fit"] = {{"applied", r.consistent_fitted},
                         {"ran", r.fit_ran},
                         {"note", r.consistent_fit_note},
                         {"residual_rms_m", r.fit_residual_rms_m},
                         {"fitted_lengths_m", r.fitted_lengths_m}};
  nlohmann::json cut = nlohmann::json::object();
  for (const auto& f : r.filters) {
    nlohmann::json c = {{"cutoff_hz", f.cutoff_hz}, {"short_runs", f.short_runs}};
    if (!f.residual.cutoff_hz.empty()) {
      c["residual_analysis_cutoff_hz"] = f.residual_cutoff_hz;
      c["clamped"] = f.clamped;
      c["noise_residual"] = J(f.residual.noise_residual);
      // RMS residual of the data about the filtered curve at the cut-off used.
      const auto& fc = f.residual.cutoff_hz;
      const auto it = std::lower_bound(fc.begin(), fc.end(), f.cutoff_hz);
      if (it != fc.end()) c["residual_rms_at_cutoff"] = J(f.residual.residual[it - fc.begin()]);
    } else {
      c["residual_analysis_cutoff_hz"] = nullptr;
    }
    cut[f.column] = c;
  }
  j["filters"] = cut;
  j["filter_rule"] = {{"rule", r.cutoff_rule}, {"note", r.cutoff_rule_note}};
  j["processing"] = {{"double_pass_correction", r.double_pass_correction},
                     {"pad_mode", r.pad_mode},
                     {"derivative_method", r.derivative_method},
                     {"spline_boundary", r.spline_boundary},
                     {"force_filter",
                      {{"cutoff_hz", r.force_filter.cutoff_hz},
                       {"double_pass_correction", r.force_filter.double_pass_correction},
                       {"pad_mode", PadModeName(r.force_filter.pad)},
                       {"pad_samples", r.force_filter.pad_samples},
                       {"end_fit_samples", r.force_filter.end_fit_samples},
                       {"prediction_order", r.force_filter.prediction_order},
                       {"min_run_samples", r.force_filter.min_run_samples}}}};
  j["warnings"] = r.warnings;
  j["length_variation"] = r.length_variation;
  j["joint_angles_outside_range"] = r.joint_angles_outside_range;
  if (!r.time_grid_note.empty()) j["time_grid"] = r.time_grid_note;
  nlohmann::json model = nlohmann::json::object();
  for (const std::string& s : segs) {
    const SegmentModel& m = r.model.at(s);
    model[s] = {{"proximal", m.proximal},
                {"distal", m.distal},
                {"axis_from", m.axis_from},
                {"axis_to", m.axis_to},
                {"length_m", m.length_m},
                {"mass_kg", m.mass_kg},
                {"com_from_proximal_m", m.com_from_proximal_m},
                {"inertia_kgm2", m.inertia_kgm2},
                {"source", m.source}};
  }
  j["model"] = model;
  nlohmann::json missing = nlohmann::json::array();
  for (const auto& m : r.missing) missing.push_back({{"segment", m.name}, {"reason", m.reason}});
  j["missing_segments"] = missing;
  nlohmann::json absent = nlohmann::json::array();
  for (const auto& m : r.biomodel_absent) absent.push_back({{"segment", m.name}, {"reason", m.reason}});
  j["biomodel"] = {{"model", r.biomodel}, {"segments", r.biomodel_segments}, {"absent", absent}};
  nlohmann::json ev = nlohmann::json::array();
  for (const auto& e : r.events) {
    ev.push_back({{"type", e.type}, {"side", e.side}, {"source", e.source}, {"time_s", e.time_s}, {"frame", e.frame}});
  }
  j["events"] = ev;
  nlohmann::json cyc = nlohmann::json::array();
  for (const auto& c : r.cycles) cyc.push_back({{"start_s", c.start_s}, {"end_s", c.end_s}});
  j["cycles"] = cyc;
  j["files"] = {"landmarks_m.csv", "segments.csv", "angles.csv", "cycles.csv", "residuals.csv"};
  // Written last: a kinematics.json that exists means the directory is complete.
  WriteJsonFile(dir / "kinematics.json", j);
}

KinematicsResult ReadKinematicsDir(const std::filesystem::path& dir) {
  const std::filesystem::path jp = dir / "kinematics.json";
  const nlohmann::json j = ReadJsonFile(jp);
  KinematicsResult r;
  auto need = [&](const nlohmann::json& o, const char* key, const std::string& where) -> const nlohmann::json& {
    if (!o.is_object() || !o.contains(key)) throw InputError(Cat(jp.string(), ": missing field '", where, key, "'"));
    return o.at(key);
  };
  try {
    r.walking_direction = need(j, "walking_direction", "").get<std::string>();
    r.sample_rate_hz = need(j, "sample_rate_hz", "").get<double>();
    const nlohmann::json& cf = need(j, "consistent_fit", "");
    r.consistent_fitted = need(cf, "applied", "consistent_fit.").get<bool>();
    r.fit_ran = need(cf, "ran", "consistent_fit.").get<bool>();
    r.consistent_fit_note = need(cf, "note", "consistent_fit.").get<std::string>();
    r.fit_residual_rms_m = need(cf, "residual_rms_m", "consistent_fit.").get<double>();
    r.fitted_lengths_m = need(cf, "fitted_lengths_m", "consistent_fit.").get<std::map<std::string, double>>();
    for (const auto& [name, m] : need(j, "model", "").items()) {
      SegmentModel s;
      const std::string w = "model." + name + ".";
      s.name = name;
      s.proximal = need(m, "proximal", w).get<std::string>();
      s.distal = need(m, "distal", w).get<std::string>();
      s.axis_from = need(m, "axis_from", w).get<std::string>();
      s.axis_to = need(m, "axis_to", w).get<std::string>();
      s.length_m = need(m, "length_m", w).get<double>();
      s.mass_kg = need(m, "mass_kg", w).get<double>();
      s.com_from_proximal_m = need(m, "com_from_proximal_m", w).get<double>();
      s.inertia_kgm2 = need(m, "inertia_kgm2", w).get<double>();
      s.source = need(m, "source", w).get<std::string>();
      r.model[name] = s;
    }
    if (j.contains("biomodel")) {  // optional: directories written before it existed
      const nlohmann::json& b = j["biomodel"];
      r.biomodel = need(b, "model", "biomodel.").get<std::string>();
      r.biomodel_segments = need(b, "segments", "biomodel.").get<std::vector<std::string>>();
      for (const auto& m : need(b, "absent", "biomodel.")) {
        r.biomodel_absent.push_back({need(m, "segment", "biomodel.absent[].").get<std::string>(),
                                     need(m, "reason", "biomodel.absent[].").get<std::string>()});
      }
    }
    if (j.contains("processing")) {  // optional: directories written before it existed
      const nlohmann::json& pr = j["processing"];
      r.double_pass_correction = need(pr, "double_pass_correction", "processing.").get<bool>();
      r.pad_mode = need(pr, "pad_mode", "processing.").get<std::string>();
      r.derivative_method = need(pr, "derivative_method", "processing.").get<std::string>();
      r.spline_boundary = need(pr, "spline_boundary", "processing.").get<std::string>();
      if (pr.contains("force_filter")) {
        const nlohmann::json& ff = pr["force_filter"];
        const std::string w = "processing.force_filter.";
        r.force_filter.cutoff_hz = need(ff, "cutoff_hz", w).get<double>();
        r.force_filter.double_pass_correction = need(ff, "double_pass_correction", w).get<bool>();
        r.force_filter.pad = ParsePadMode(need(ff, "pad_mode", w).get<std::string>(), jp.string() + ": " + w + "pad_mode");
        r.force_filter.pad_samples = need(ff, "pad_samples", w).get<int>();
        r.force_filter.end_fit_samples = need(ff, "end_fit_samples", w).get<int>();
        r.force_filter.prediction_order = need(ff, "prediction_order", w).get<int>();
        r.force_filter.min_run_samples = need(ff, "min_run_samples", w).get<int>();
      } else {
        // Written before the force filter was recorded: the design of these settings at the
        // median cut-off of the coordinates.
        r.force_filter.double_pass_correction = r.double_pass_correction;
        r.force_filter.pad = ParsePadMode(r.pad_mode, jp.string() + ": processing.pad_mode");
        r.force_filter.cutoff_hz = -1.0;  // set below from the coordinates' cut-offs
      }
    }
    if (j.contains("warnings")) r.warnings = j["warnings"].get<std::vector<std::string>>();
    if (j.contains("length_variation")) r.length_variation = j["length_variation"].get<std::map<std::string, double>>();
    if (j.contains("time_grid")) r.time_grid_note = j["time_grid"].get<std::string>();
    if (j.contains("joint_angles_outside_range"))
      r.joint_angles_outside_range = j["joint_angles_outside_range"].get<std::map<std::string, int>>();
    for (const auto& m : need(j, "missing_segments", "")) {
      r.missing.push_back({need(m, "segment", "missing_segments[].").get<std::string>(),
                           need(m, "reason", "missing_segments[].").get<std::string>()});
    }
    for (const auto& e : need(j, "events", "")) {
      GaitEvent g;
      g.type = need(e, "type", "events[].").get<std::string>();
      g.side = need(e, "side", "events[].").get<std::string>();
      g.source = need(e, "source", "events[].").get<std::string>();
      g.time_s = need(e, "time_s", "events[].").get<double>();
      g.frame = need(e, "frame", "events[].").get<long long>();
      r.events.push_back(g);
    }
    if (j.contains("filter_rule")) {
      r.cutoff_rule = need(j["filter_rule"], "rule", "filter_rule.").get<std::string>();
      r.cutoff_rule_note = need(j["filter_rule"], "note", "filter_rule.").get<std::string>();
    }
    for (const auto& [col, c] : need(j, "filters", "").items()) {
      CoordinateFilterInfo f;
      f.column = col;
      f.cutoff_hz = need(c, "cutoff_hz", "filters." + col + ".").get<double>();
      if (c.contains("residual_analysis_cutoff_hz") && c["residual_analysis_cutoff_hz"].is_number()) {
        f.residual_cutoff_hz = c["residual_analysis_cutoff_hz"].get<double>();
      }
      r.filters.push_back(f);
    }
    if (!j.contains("processing") || r.force_filter.cutoff_hz < 0.0) {
      // No recorded force filter (directories written before it existed): the median of the
      // coordinates' cut-offs with the recorded design, as the dynamics did then.
      std::vector<double> c;
      for (const CoordinateFilterInfo& f : r.filters) {
        if (f.cutoff_hz > 0) c.push_back(f.cutoff_hz);
      }
      std::sort(c.begin(), c.end());
      r.force_filter.double_pass_correction = r.double_pass_correction;
      r.force_filter.cutoff_hz = c.empty() ? 0.0 : c[c.size() / 2];
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(Cat(jp.string(), ": malformed: ", e.what()));
  }
  if (r.walking_direction != "left_to_right" && r.walking_direction != "right_to_left") {
    throw InputError(Cat(jp.string(), ": field 'walking_direction' = '", r.walking_direction,
                         "': must be left_to_right or right_to_left"));
  }

  r.landmarks_m = ReadLandmarkCsv(dir / "landmarks_m.csv");
  if (r.landmarks_m.unit != "m") {
    throw InputError(Cat((dir / "landmarks_m.csv").string(), ": landmarks must be in m"));
  }
  r.frame = r.landmarks_m.frame;
  r.time_s = r.landmarks_m.time_s;
  const std::size_t n = r.time_s.size();

  CsvReadOptions opt;
  opt.require_frame = true;
  const std::filesystem::path sp = dir / "segments.csv";
  const TimeSeries seg = ReadTimeSeriesCsv(sp, opt);
  if (seg.rows() != n) throw InputError(Cat(sp.string(), ": ", seg.rows(), " rows but landmarks_m.csv has ", n));
  auto col = [&](const TimeSeries& ts, const std::filesystem::path& p, const std::string& name) -> const std::vector<double>& {
    if (!ts.Has(name)) throw InputError(Cat(p.string(), ": missing column '", name, "'"));
    return ts.Column(name);
  };
  for (const auto& [name, m] : r.model) {
    SegmentKinematics k;
    k.angle_rad = Scaled(col(seg, sp, name + "_angle_deg"), 1.0 / kRadToDeg);
    k.omega_radps = col(seg, sp, name + "_omega_radps");
    k.alpha_radps2 = col(seg, sp, name + "_alpha_radps2");
    auto vec = [&](const char* x, const char* y) {
      const auto& cx = col(seg, sp, name + x);
      const auto& cy = col(seg, sp, name + y);
      std::vector<Eigen::Vector2d> v(n);
      for (std::size_t i = 0; i < n; ++i) v[i] = {cx[i], cy[i]};
      return v;
    };
    k.com_m = vec("_com_x_m", "_com_y_m");
    k.com_v_mps = vec("_com_vx_mps", "_com_vy_mps");
    k.com_a_mps2 = vec("_com_ax_mps2", "_com_ay_mps2");
    r.segments[name] = std::move(k);
  }
  const std::filesystem::path ap = dir / "angles.csv";
  const TimeSeries ang = ReadTimeSeriesCsv(ap, opt);
  if (ang.rows() != n) throw InputError(Cat(ap.string(), ": ", ang.rows(), " rows but landmarks_m.csv has ", n));
  for (const char* jn : kJointNames) {
    r.joint_angles_rad[jn] = Scaled(col(ang, ap, std::string(jn) + "_deg"), 1.0 / kRadToDeg);
  }
  return r;
}

}  // namespace sagitta
