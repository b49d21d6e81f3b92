#include "kinematics/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "core/csv.h"
#include "core/error.h"
#include "core/finite_runs.h"

#include "kinematics/consistent_fit.h"

namespace sagitta {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Fixed angle axes of the known segments (docs/conventions.md): from -> to.
struct Axis {
  const char* from;
  const char* to;
};
const std::map<std::string, Axis>& KnownAxes() {
  static const std::map<std::string, Axis> axes = {
      {"hat", {"trochanter", "shoulder"}},         {"thigh", {"condyle", "trochanter"}},
      {"leg", {"malleolus", "condyle"}},           {"foot", {"heel", "metatarsal"}},
      {"far_thigh", {"far_condyle", "trochanter"}}, {"far_leg", {"far_malleolus", "far_condyle"}},
      {"far_foot", {"far_heel", "far_metatarsal"}}};
  return axes;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

// Named point trajectories (canonical landmarks; far_* when given) with derivatives.
struct PointTraj {
  Derivatives x, y;
};

}  // namespace

void KinematicsOptions::Check() const {
  SAGITTA_CHECK_OPTION(cutoff_hz >= 0.0 && std::isfinite(cutoff_hz), "cutoff_hz", cutoff_hz,
                       ">= 0 (0 = residual analysis)");
  SAGITTA_CHECK_OPTION(min_cutoff_hz > 0.0, "min_cutoff_hz", min_cutoff_hz, "> 0");
  SAGITTA_CHECK_OPTION(max_cutoff_hz >= min_cutoff_hz, "max_cutoff_hz", max_cutoff_hz, ">= min_cutoff_hz");
  SAGITTA_CHECK_OPTION(uniform_time_tolerance > 0.0 && uniform_time_tolerance < 0.5, "uniform_time_tolerance",
                       uniform_time_tolerance, "in (0, 0.5)");
  SAGITTA_CHECK_OPTION(walking_direction == "auto" || walking_direction == "left_to_right" ||
                           walking_direction == "right_to_left",
                       "walking_direction", walking_direction, "auto, left_to_right or right_to_left");
  SAGITTA_CHECK_OPTION(force_threshold_n > 0.0, "force_threshold_n", force_threshold_n, "> 0");
  SAGITTA_CHECK_OPTION(cycle_points >= 2, "cycle_points", cycle_points, ">= 2");
  SAGITTA_CHECK_OPTION(spline_boundary != SplineBoundary::kClamped, "spline_boundary", "clamped",
                       "not_a_knot or natural (no end slopes to clamp to)");
  residual.Check();
  ButterworthOptions f = filter;
  f.cutoff_hz = 1.0;
  f.Check();
}

// ------------------------------------------------------------------------------------------------
// Column map

ColumnMap ColumnMap::Parse(const std::string& spec) {
  ColumnMap m;
  std::size_t pos = 0;
  while (pos <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', pos), spec.size());
    const std::string entry = spec.substr(pos, comma - pos);
    pos = comma + 1;
    if (entry.empty()) {
      if (comma >= spec.size()) break;
      throw InputError(Cat("--map '", spec, "': empty entry"));
    }
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size()) {
      throw InputError(Cat("--map entry '", entry, "': expected <source marker>=<landmark>"));
    }
    const std::string src = entry.substr(0, eq), dst = entry.substr(eq + 1);
    if (!ParseLandmark(dst)) {
      throw InputError(Cat("--map entry '", entry, "': '", dst,
                           "' is not a landmark (shoulder, trochanter, condyle, malleolus, heel, metatarsal)"));
    }
    if (m.rename.count(src)) throw InputError(Cat("--map entry '", entry, "': marker '", src, "' mapped twice"));
    m.rename[src] = dst;
  }
  std::set<std::string> targets;
  for (const auto& [s, d] : m.rename) {
    if (!targets.insert(d).second) throw InputError(Cat("--map '", spec, "': landmark '", d, "' mapped twice"));
  }
  return m;
}

LandmarkTable ReadLandmarksMapped(const std::filesystem::path& path, const ColumnMap& map) {
  CsvReadOptions opt;
  opt.require_frame = true;
  const TimeSeries in = ReadTimeSeriesCsv(path, opt);
  // Rename <marker>_<x|y>_<unit> columns and convert cm / mm to m.
  TimeSeries out(in.time_s(), in.frame());
  std::set<std::string> mapped_seen;
  for (const std::string& name : in.ColumnNames()) {
    if (in.IsText(name)) continue;
    std::string marker, axis, unit;
    const std::size_t u = name.rfind('_');
    if (u == std::string::npos || u < 2) continue;
    const std::size_t a = name.rfind('_', u - 1);
    if (a == std::string::npos) continue;
    marker = name.substr(0, a);
    axis = name.substr(a + 1, u - a - 1);
    unit = name.substr(u + 1);
    if (axis != "x" && axis != "y") continue;
    std::string landmark = marker;
    if (const auto it = map.rename.find(marker); it != map.rename.end()) {
      landmark = it->second;
      mapped_seen.insert(marker);
    } else if (map.rename.size() > 0 && !ParseLandmark(marker)) {
      continue;  // another marker of the source (e.g. Winter's fibula, toe): not used
    } else if (!ParseLandmark(marker)) {
      continue;
    }
    double scale = 1.0;
    std::string out_unit = unit;
    if (unit == "cm") {
      scale = 0.01;
      out_unit = "m";
    } else if (unit == "mm") {
      scale = 0.001;
      out_unit = "m";
    } else if (unit != "m" && unit != "px") {
      throw InputError(Cat(path.string(), ": column '", name, "': unit '", unit, "' is not px, m, cm or mm"));
    }
    std::vector<double> v = in.Column(name);
    for (double& x : v) x *= scale;
    const std::string out_name = landmark + "_" + axis + "_" + out_unit;
    if (out.Has(out_name)) {
      throw InputError(Cat(path.string(), ": column '", name, "' maps onto '", out_name, "' which is already present"));
    }
    out.AddColumn(out_name, std::move(v));
  }
  for (const auto& [src, dst] : map.rename) {
    if (!mapped_seen.count(src)) {
      throw InputError(Cat(path.string(), ": --map names marker '", src, "' but the file has no column '", src,
                           "_x_<unit>'"));
    }
  }
  return LandmarkTableFromTimeSeries(out, path.string());
}

// ------------------------------------------------------------------------------------------------
// Pipeline

namespace {

// Lookup of a named point in the landmark table (canonical names only).
bool PointPresent(const LandmarkTable& t, const std::string& name) {
  const auto l = ParseLandmark(name);
  return l && t.Present(*l);
}

void DetectEventsFromKinematics(const std::vector<double>& t, const std::vector<long long>& frame,
                                const std::map<std::string, PointTraj>& pts, std::vector<GaitEvent>* events) {
  // Zeni et al. (2008) coordinate method with the trochanter standing in for the pelvis: heel
  // strike near the maximum of (heel - trochanter) x, toe-off at the minimum of
  // (metatarsal - trochanter) x (walking frame). The heel strike is then refined to the first
  // local minimum of the heel height within 0.15 s after that maximum (the heel stops
  // descending), which matches Winter's force-plate heel contacts (kinematics/winter_test.cpp).
  const auto troch = pts.find("trochanter");
  if (troch == pts.end()) return;
  const std::size_t n = t.size();
  auto extrema = [&](const std::vector<double>& rel, bool maxima) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (!std::isfinite(rel[i - 1]) || !std::isfinite(rel[i]) || !std::isfinite(rel[i + 1])) continue;
      const bool ext = maxima ? (rel[i] > rel[i - 1] && rel[i] >= rel[i + 1]) : (rel[i] < rel[i - 1] && rel[i] <= rel[i + 1]);
      if (ext) idx.push_back(i);
    }
    // Keep only the dominant extremum per half-range lobe: drop those closer than 0.3 s to a more
    // extreme one (gait cycles last ~1 s; small wiggles are noise).
    std::vector<std::size_t> keep;
    for (std::size_t i : idx) {
      bool dominated = false;
      for (std::size_t j : idx) {
        if (j != i && std::abs(t[j] - t[i]) < 0.3 && (maxima ? rel[j] > rel[i] : rel[j] < rel[i])) dominated = true;
      }
      if (!dominated) keep.push_back(i);
    }
    return keep;
  };
  auto add = [&](const char* type, std::size_t i) {
    GaitEvent e;
    e.type = type;
    e.side = "near";
    e.source = "kinematics";
    e.time_s = t[i];
    e.frame = frame[i];
    events->push_back(e);
  };
  if (const auto heel = pts.find("heel"); heel != pts.end()) {
    std::vector<double> rel(n);
    for (std::size_t i = 0; i < n; ++i) rel[i] = heel->second.x.p[i] - troch->second.x.p[i];
    for (std::size_t i : extrema(rel, true)) {
      std::size_t hs = i;
      for (std::size_t k = i + 1; k + 1 < n && t[k] - t[i] <= 0.15; ++k) {
        const std::vector<double>& vy = heel->second.y.v;
        if (std::isfinite(vy[k]) && std::isfinite(vy[k - 1]) && vy[k - 1] < 0.0 && vy[k] >= 0.0) {
          hs = std::abs(vy[k - 1]) < std::abs(vy[k]) ? k - 1 : k;
          break;
        }
      }
      add("heel_strike", hs);
    }
  }
  if (const auto met = pts.find("metatarsal"); met != pts.end()) {
    std::vector<double> rel(n);
    for (std::size_t i = 0; i < n; ++i) rel[i] = met->second.x.p[i] - troch->second.x.p[i];
    for (std::size_t i : extrema(rel, false)) add("toe_off", i);
  }
}

void DetectEventsFromForces(const TimeSeries& f, const std::vector<double>& t, const std::vector<long long>& frame,
                            double threshold, std::vector<GaitEvent>* events) {
  if (!f.Has("fy_N")) throw InputError("forces: missing column 'fy_N'");
  const std::vector<double>& fy = f.Column("fy_N");
  auto nearest = [&](double ts) {
    const auto it = std::lower_bound(t.begin(), t.end(), ts);
    std::size_t i = static_cast<std::size_t>(it - t.begin());
    if (i >= t.size()) i = t.size() - 1;
    if (i > 0 && std::abs(t[i - 1] - ts) < std::abs(t[i] - ts)) --i;
    return i;
  };
  for (std::size_t i = 1; i < fy.size(); ++i) {
    if (!std::isfinite(fy[i]) || !std::isfinite(fy[i - 1])) continue;
    const bool up = fy[i - 1] < threshold && fy[i] >= threshold;
    const bool down = fy[i - 1] >= threshold && fy[i] < threshold;
    if (!up && !down) continue;
    const double tt = f.time_s()[i - 1] + (threshold - fy[i - 1]) / (fy[i] - fy[i - 1]) * (f.time_s()[i] - f.time_s()[i - 1]);
    GaitEvent e;
    e.type = up ? "heel_strike" : "toe_off";
    e.side = "near";
    e.source = "forces";
    e.time_s = tt;
    e.frame = frame[nearest(tt)];
    events->push_back(e);
  }
}

}  // namespace

KinematicsResult ComputeKinematics(const LandmarkTable& input_m_lab, const Subject& subject,
                                   const KinematicsOptions& options, const TimeSeries* forces) {
  options.Check();
  if (input_m_lab.unit != "m") {
    throw InputError(Cat("kinematics: landmarks are in '", input_m_lab.unit,
                         "', expected metres (unit 'm'; px input needs --calib)"));
  }
  const std::size_t n = input_m_lab.rows();
  if (n < 8) throw InputError(Cat("kinematics: only ", n, " frames (need at least 8)"));
  KinematicsResult r;
  r.frame = input_m_lab.frame;
  r.time_s = input_m_lab.time_s;

  // Uniform sampling (within tolerance): the grid is used for filtering and derivatives.
  const double t0 = r.time_s.front();
  const double dt = (r.time_s.back() - t0) / static_cast<double>(n - 1);
  std::vector<double> grid(n);
  double max_dev = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    grid[i] = t0 + static_cast<double>(i) * dt;
    max_dev = std::max(max_dev, std::abs(r.time_s[i] - grid[i]));
  }
  if (max_dev > options.uniform_time_tolerance * dt) {
    throw InputError(Cat("kinematics: time_s is not uniformly sampled (a sample is ", max_dev,
                         " s off the uniform grid of dt = ", dt, " s; tolerance ", options.uniform_time_tolerance,
                         " dt)"));
  }
  r.sample_rate_hz = 1.0 / dt;
  r.double_pass_correction = options.filter.double_pass_correction;
  r.pad_mode = PadModeName(options.filter.pad);
  r.derivative_method = DerivativeMethodName(options.derivatives);
  r.spline_boundary = SplineBoundaryName(options.spline_boundary);

  // Walking direction from the trochanter's mean x velocity (any landmark if none).
  LandmarkTable walk = input_m_lab;
  if (options.walking_direction == "auto") {
    int li = LandmarkIndex(Landmark::kTrochanter);
    if (!walk.Present(Landmark::kTrochanter)) {
      li = -1;
      for (Landmark l : kAllLandmarks) {
        if (walk.Present(l)) {
          li = LandmarkIndex(l);
          break;
        }
      }
    }
    SAGITTA_CHECK(li >= 0);
    double first = kNaN, last = kNaN;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = walk.x[li][i];
      if (std::isfinite(x)) {
        if (!std::isfinite(first)) first = x;
        last = x;
      }
    }
    if (!std::isfinite(first) || first == last) {
      throw InputError(Cat("kinematics: cannot detect the walking direction: landmark '", kLandmarkNames[li],
                           "' does not move in x (use --walking-direction)"));
    }
    r.walking_direction = last > first ? "left_to_right" : "right_to_left";
  } else {
    r.walking_direction = options.walking_direction;
  }
  if (r.walking_direction == "right_to_left") {
    for (auto& xs : walk.x) {
      for (double& v : xs) v = -v;
    }
  }

  // Filter every coordinate.
  r.landmarks_m = walk;
  for (Landmark l : kAllLandmarks) {
    if (!walk.Present(l)) continue;
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double>& col = axis == 0 ? r.landmarks_m.x[LandmarkIndex(l)] : r.landmarks_m.y[LandmarkIndex(l)];
      CoordinateFilterInfo info;
      info.column = axis == 0 ? LandmarkColumnX(l, "m") : LandmarkColumnY(l, "m");
      std::size_t finite = 0;
      for (double v : col) finite += std::isfinite(v) ? 1 : 0;
      if (finite == 0) throw InputError(Cat("kinematics: column '", info.column, "' has no valid sample"));
      if (options.cutoff_hz > 0.0) {
        info.cutoff_hz = options.cutoff_hz;
      } else {
        info.residual = ResidualAnalysis(col, r.sample_rate_hz, options.residual);
        info.residual_cutoff_hz = info.residual.chosen_cutoff_hz;
        info.cutoff_hz = std::clamp(info.residual_cutoff_hz, options.min_cutoff_hz,
                                    std::min(options.max_cutoff_hz, 0.45 * r.sample_rate_hz));
        info.clamped = info.residual.clamped || info.cutoff_hz != info.residual_cutoff_hz;
      }
      ButterworthOptions fo = options.filter;
      fo.cutoff_hz = info.cutoff_hz;
      FilterReport rep;
      col = ButterworthFiltFilt(col, r.sample_rate_hz, fo, &rep);
      info.short_runs = rep.short_runs;
      r.filters.push_back(std::move(info));
    }
  }

  // Kinematically consistent fit: applied, or run only to report lengths and residuals.
  r.consistent_fit_note = "not requested";
  r.biomodel = "none: the consistent fit was not requested";
  if (options.consistent_fit || options.report_consistent_fit) {
    bool all = true;
    for (Landmark l : kAllLandmarks) all = all && r.landmarks_m.Present(l);
    if (!all) {
      r.consistent_fit_note = "not run: the fit needs all six near-side landmarks";
      r.biomodel = "none: the consistent fit needs all six near-side landmarks";
    } else {
      ConsistentFitOptions fo;
      const Model model(false, MedianGeometry(r.landmarks_m, nullptr));
      const ConsistentFitResult fit = FitConsistent(model, r.landmarks_m, fo);
      r.fit_ran = true;
      r.fit_residual_rms_m = fit.residual_rms_m_all;
      const Geometry& g = fit.model.geometry();
      r.fitted_lengths_m = {{"hat_m", g.hat_m},
                            {"thigh_m", g.near.thigh_m},
                            {"leg_m", g.near.leg_m},
                            {"heel_m", g.near.heel_m},
                            {"metatarsal_m", g.near.metatarsal_m},
                            {"foot_angle_rad", g.near.foot_angle_rad},
                            {"foot_m", g.near.FootLength()}};
      if (options.consistent_fit) {
        // The rigid model would place a landmark the input lacks in that frame (e.g. the
        // trochanter entering the image) through the chain of the others; near-collinear segments
        // make that ill-conditioned (12 deg hip error measured on synth_default's first tracked
        // frame), and it is a guess the filtered markers do not make. So the fitted landmarks keep
        // the input's gaps: the fit corrects what was measured and invents nothing.
        LandmarkTable fitted = fit.landmarks;
        for (Landmark l : kAllLandmarks) {
          const int k = LandmarkIndex(l);
          for (std::size_t i = 0; i < n; ++i) {
            if (!std::isfinite(r.landmarks_m.x[k][i]) || !std::isfinite(r.landmarks_m.y[k][i])) {
              fitted.x[k][i] = fitted.y[k][i] = kNaN;
            }
          }
        }
        r.landmarks_m = std::move(fitted);
        r.consistent_fitted = true;
      }
      r.consistent_fit_note = Cat(options.consistent_fit ? "applied" : "reported only (not applied)", ": ",
                                  fit.summary.iterations, " iterations, ", fit.summary.converged ? "converged" : "not converged");
      // The landmark table holds the six near-side landmarks only: the far leg is never tracked
      // here, so the model is the paper's ½HAT + one leg (its dynamic analysis' bodies 1-4).
      r.biomodel = fit.model.Describe();
      for (int s = 0; s < fit.model.num_segments(); ++s) {
        r.biomodel_segments.emplace_back(SegmentName(fit.model.segments()[s].id));
      }
      for (Segment s : {Segment::kFarThigh, Segment::kFarLeg, Segment::kFarFoot}) {
        r.biomodel_absent.push_back(
            {std::string(SegmentName(s)),
             "far leg not tracked (no far_condyle, far_malleolus, far_heel, far_metatarsal landmarks): "
             "the model is ½HAT + near leg, as in the method paper"});
      }
    }
  }

  // Derivatives of every point (options.derivatives) of the (filtered, consistent) positions.
  std::map<std::string, PointTraj> pts;
  for (Landmark l : kAllLandmarks) {
    if (!r.landmarks_m.Present(l)) continue;
    PointTraj p;
    p.x = ComputeDerivatives(r.landmarks_m.x[LandmarkIndex(l)], grid, options.derivatives,
                             options.spline_boundary);
    p.y = ComputeDerivatives(r.landmarks_m.y[LandmarkIndex(l)], grid, options.derivatives,
                             options.spline_boundary);
    pts[std::string(LandmarkName(l))] = std::move(p);
  }

  // Segment models: the subject file's segments override / extend Winter's table.
  const auto& table = WinterSegmentTable(options.anthropometry);
  const std::string table_name(AnthropometricTableName(options.anthropometry));
  std::set<std::string> names;
  for (const char* s : {"hat", "thigh", "leg", "foot"}) names.insert(s);
  for (const auto& [name, p] : subject.segments) names.insert(name);
  auto known_point = [](const std::string& p) { return ParseLandmark(p).has_value() || p.rfind("far_", 0) == 0; };
  for (const std::string& name : names) {
    SegmentModel m;
    m.name = name;
    const auto sub = subject.segments.find(name);
    const auto tab = table.find(name);
    const SegmentParameters* sp = sub != subject.segments.end() ? &sub->second : nullptr;
    if (sp != nullptr) {
      m.proximal = sp->proximal;
      m.distal = sp->distal;
      for (const std::string& p : {m.proximal, m.distal}) {
        if (!known_point(p)) {
          throw InputError(Cat("subject: field 'segments.", name, "': '", p,
                               "' is not a landmark (shoulder, trochanter, condyle, malleolus, heel, metatarsal)"));
        }
      }
    } else {
      m.proximal = tab->second.proximal;
      m.distal = tab->second.distal;
    }
    if (const auto ax = KnownAxes().find(name); ax != KnownAxes().end()) {
      m.axis_from = ax->second.from;
      m.axis_to = ax->second.to;
    } else {
      m.axis_from = m.distal;
      m.axis_to = m.proximal;
    }
    std::string missing_point;
    for (const std::string& p : {m.proximal, m.distal, m.axis_from, m.axis_to}) {
      if (!PointPresent(r.landmarks_m, p) && missing_point.empty()) missing_point = p;
    }
    if (!missing_point.empty()) {
      r.missing.push_back({name, Cat("landmark '", missing_point, "' not in the input")});
      continue;
    }
    // Length: subject file, else the median distance of the (consistent) landmarks.
    const PointTraj& P = pts.at(m.proximal);
    const PointTraj& D = pts.at(m.distal);
    std::vector<double> dist(n);
    for (std::size_t i = 0; i < n; ++i) dist[i] = std::hypot(D.x.p[i] - P.x.p[i], D.y.p[i] - P.y.p[i]);
    std::vector<std::string> from_subject;
    if (sp && sp->length_m) {
      m.length_m = *sp->length_m;
      from_subject.push_back("length_m");
    } else {
      m.length_m = Median(dist);
    }
    if (!(m.length_m > 0.0)) {
      r.missing.push_back({name, Cat("no frame with both '", m.proximal, "' and '", m.distal, "'")});
      continue;
    }
    const bool need_table = !(sp && sp->mass_kg && sp->com_from_proximal_m && sp->inertia_kgm2);
    if (need_table && tab == table.end()) {
      throw InputError(Cat("subject: field 'segments.", name,
                           "': a segment outside Winter's table needs mass_kg, com_from_proximal_m and inertia_kgm2"));
    }
    if (need_table && !(subject.mass_kg > 0.0)) {
      throw InputError(Cat("subject: field 'mass_kg' = ", subject.mass_kg, ": must be > 0 to scale Winter's table"));
    }
    SegmentInertia scaled{};
    if (need_table) scaled = ScaleSegment(tab->second, subject.mass_kg, m.length_m);
    m.mass_kg = (sp && sp->mass_kg) ? *sp->mass_kg : scaled.mass_kg;
    if (sp && sp->mass_kg) from_subject.push_back("mass_kg");
    m.com_from_proximal_m = (sp && sp->com_from_proximal_m) ? *sp->com_from_proximal_m : scaled.com_from_proximal_m;
    if (sp && sp->com_from_proximal_m) from_subject.push_back("com_from_proximal_m");
    if (sp && sp->inertia_kgm2) {
      m.inertia_kgm2 = *sp->inertia_kgm2;
      from_subject.push_back("inertia_kgm2");
    } else if (sp && sp->mass_kg && tab != table.end()) {
      // Explicit mass, table radius of gyration.
      const double k = tab->second.gyration_fraction * m.length_m;
      m.inertia_kgm2 = m.mass_kg * k * k;
    } else {
      m.inertia_kgm2 = scaled.inertia_kgm2;
    }
    if (from_subject.empty()) {
      m.source = table_name;
    } else if (!need_table && from_subject.size() == 4) {
      m.source = "subject";
    } else {
      std::string list;
      for (const auto& f : from_subject) list += (list.empty() ? "" : ",") + f;
      m.source = need_table ? Cat("subject(", list, ")+", table_name) : Cat("subject(", list, ")+data(length_m)");
    }

    // Kinematics.
    SegmentKinematics k;
    const PointTraj& A = pts.at(m.axis_from);
    const PointTraj& B = pts.at(m.axis_to);
    const double f = m.com_from_proximal_m / m.length_m;
    k.angle_rad.assign(n, kNaN);
    k.omega_radps.assign(n, kNaN);
    k.alpha_radps2.assign(n, kNaN);
    k.com_m.assign(n, Eigen::Vector2d::Constant(kNaN));
    k.com_v_mps = k.com_m;
    k.com_a_mps2 = k.com_m;
    double prev = kNaN;
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = B.x.p[i] - A.x.p[i], dy = B.y.p[i] - A.y.p[i];
      if (std::isfinite(dx) && std::isfinite(dy)) {
        double th = std::atan2(dy, dx);
        if (std::isfinite(prev)) th += 2.0 * std::numbers::pi * std::round((prev - th) / (2.0 * std::numbers::pi));
        k.angle_rad[i] = th;
        prev = th;
        // theta = atan2(dy, dx): omega = (dx dy' - dy dx') / r^2,
        // alpha = (dx dy'' - dy dx'') / r^2 - 2 omega (dx dx' + dy dy') / r^2.
        const double vx = B.x.v[i] - A.x.v[i], vy = B.y.v[i] - A.y.v[i];
        const double ax = B.x.a[i] - A.x.a[i], ay = B.y.a[i] - A.y.a[i];
        const double r2 = dx * dx + dy * dy;
        const double w = (dx * vy - dy * vx) / r2;
        k.omega_radps[i] = w;
        k.alpha_radps2[i] = (dx * ay - dy * ax) / r2 - 2.0 * w * (dx * vx + dy * vy) / r2;
      }
      k.com_m[i] = {P.x.p[i] + f * (D.x.p[i] - P.x.p[i]), P.y.p[i] + f * (D.y.p[i] - P.y.p[i])};
      k.com_v_mps[i] = {P.x.v[i] + f * (D.x.v[i] - P.x.v[i]), P.y.v[i] + f * (D.y.v[i] - P.y.v[i])};
      k.com_a_mps2[i] = {P.x.a[i] + f * (D.x.a[i] - P.x.a[i]), P.y.a[i] + f * (D.y.a[i] - P.y.a[i])};
    }
    r.model[name] = m;
    r.segments[name] = std::move(k);
  }

  // Joint angles.
  auto seg_angle = [&](const std::string& s) -> const std::vector<double>* {
    const auto it = r.segments.find(s);
    return it == r.segments.end() ? nullptr : &it->second.angle_rad;
  };
  auto joint = [&](const char* name, const char* a, const char* b, double offset) {
    std::vector<double> v(n, kNaN);
    const auto* pa = seg_angle(a);
    const auto* pb = seg_angle(b);
    if (pa && pb) {
      for (std::size_t i = 0; i < n; ++i) v[i] = (*pa)[i] - (*pb)[i] + offset;
    }
    r.joint_angles_rad[name] = std::move(v);
  };
  joint("hip_flexion", "thigh", "hat", 0.0);
  joint("knee_flexion", "thigh", "leg", 0.0);
  joint("ankle_dorsiflexion", "foot", "leg", 0.5 * std::numbers::pi);
  // Joint angles near +-pi wraps are meaningless for gait; bring each into (-pi, pi] around its
  // median so that an unwrapped segment angle a full turn off does not shift it.
  for (auto& [name, v] : r.joint_angles_rad) {
    const double med = Median(v);
    if (!std::isfinite(med)) continue;
    const double shift = 2.0 * std::numbers::pi * std::round(med / (2.0 * std::numbers::pi));
    for (double& x : v) x -= shift;
  }

  // Gait events.
  DetectEventsFromKinematics(r.time_s, r.frame, pts, &r.events);
  if (forces != nullptr) DetectEventsFromForces(*forces, r.time_s, r.frame, options.force_threshold_n, &r.events);
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });

  // Cycle-normalised curves between consecutive near heel strikes (from forces when there are
  // two, else from kinematics).
  std::vector<double> hs;
  for (const char* src : {"forces", "kinematics"}) {
    hs.clear();
    for (const GaitEvent& e : r.events) {
      if (e.type == "heel_strike" && e.side == "near" && e.source == src) hs.push_back(e.time_s);
    }
    if (hs.size() >= 2) break;
  }
  std::map<std::string, const std::vector<double>*> curves;
  for (const auto& [name, v] : r.joint_angles_rad) curves[name] = &v;
  for (const auto& [name, k] : r.segments) curves[name + "_angle"] = &k.angle_rad;
  for (std::size_t c = 0; c + 1 < hs.size(); ++c) {
    KinematicsResult::Cycle cy;
    cy.start_s = hs[c];
    cy.end_s = hs[c + 1];
    for (int k = 0; k < options.cycle_points; ++k) cy.percent.push_back(100.0 * k / (options.cycle_points - 1));
    for (const auto& [name, v] : curves) {
      // Spline of the curve over the frames covering the cycle (input times mapped to the grid).
      std::vector<double> tt, yy;
      for (std::size_t i = 0; i < n; ++i) {
        if (grid[i] >= cy.start_s - 2 * dt && grid[i] <= cy.end_s + 2 * dt && std::isfinite((*v)[i])) {
          tt.push_back(grid[i]);
          yy.push_back((*v)[i]);
        }
      }
      std::vector<double> out(cy.percent.size(), kNaN);
      if (tt.size() >= 4 && tt.front() <= cy.start_s + 1e-9 && tt.back() >= cy.end_s - 1e-9) {
        const CubicSpline s(tt, yy, {options.spline_boundary, 0.0, 0.0});
        for (std::size_t k = 0; k < out.size(); ++k) {
          out[k] = s.Value(cy.start_s + cy.percent[k] / 100.0 * (cy.end_s - cy.start_s)) * kRadToDeg;
        }
      }
      cy.curves_deg[name + "_deg"] = std::move(out);
    }
    r.cycles.push_back(std::move(cy));
  }
  return r;
}

}  // namespace sagitta
