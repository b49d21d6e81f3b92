#include "kinematics/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "core/csv.h"
#include "core/error.h"
#include "core/finite_runs.h"

#include "kinematics/chain_fit.h"
#include "kinematics/consistent_fit.h"

namespace sagitta {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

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

double RateOptimumCutoffHz(double sample_rate_hz) {
  return 0.071 * sample_rate_hz - 0.00003 * sample_rate_hz * sample_rate_hz;
}

double KinematicsOptions::MaxCutoffHz(double sample_rate_hz) const {
  const double bound = max_cutoff_follows_rate ? std::max(max_cutoff_hz, RateOptimumCutoffHz(sample_rate_hz)) : max_cutoff_hz;
  return std::min(bound, 0.45 * sample_rate_hz);
}

bool KinematicsOptions::ResidualAnalysisInapplicable(double sample_rate_hz) const {
  return low_rate_band_rule && filter_landmarks && cutoff_hz == 0.0 &&
         residual.tail_start_fraction * 0.5 * sample_rate_hz < max_cutoff_hz;
}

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
  SAGITTA_CHECK_OPTION(warn_fit_residual_m > 0.0, "warn_fit_residual_m", warn_fit_residual_m, "> 0");
  SAGITTA_CHECK_OPTION(warn_length_variation > 0.0, "warn_length_variation", warn_length_variation, "> 0");
  SAGITTA_CHECK_OPTION(spline_boundary != SplineBoundary::kClamped, "spline_boundary", "clamped",
                       "not_a_knot or natural (no end slopes to clamp to)");
  residual.Check();
  fit.Check();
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

namespace {

// ---- Steps of ComputeKinematics, in order.

// The largest offset |t_i - (t0 + i dt)| of the sample times from the grid t0 + i dt.
double MaxOffGrid(const std::vector<double>& time_s, double t0, double dt) {
  double max_dev = 0.0;
  for (std::size_t i = 0; i < time_s.size(); ++i)
    max_dev = std::max(max_dev, std::abs(time_s[i] - (t0 + static_cast<double>(i) * dt)));
  return max_dev;
}

// The uniform time grid (within tolerance) used for filtering and derivatives; sets the rate.
std::vector<double> UniformGrid(const std::vector<double>& time_s, double tolerance, double* sample_rate_hz) {
  const std::size_t n = time_s.size();
  const double t0 = time_s.front();
  const double dt = (time_s.back() - t0) / static_cast<double>(n - 1);
  std::vector<double> grid(n);
  for (std::size_t i = 0; i < n; ++i) grid[i] = t0 + static_cast<double>(i) * dt;
  const double max_dev = MaxOffGrid(time_s, t0, dt);
  if (max_dev > tolerance * dt) {
    throw InputError(Cat("kinematics: time_s is not uniformly sampled (a sample is ", max_dev,
                         " s off the uniform grid of dt = ", dt, " s; tolerance ", tolerance, " dt)"));
  }
  *sample_rate_hz = 1.0 / dt;
  return grid;
}

// Sample times off the uniform grid by more than the tolerance but by less than half a step: a
// video sampled at a rate that does not divide its own (the tracker takes, for each k/R, the
// decoded frame nearest to it: 30 fps at 25 Hz is up to half a source frame, 16.7 ms, off; 60
// and 120 fps likewise). Each coordinate's finite runs are interpolated onto the grid t0 + i dt
// (t0 the first sample's time, dt fitted by least squares) by a not-a-knot cubic spline through the samples at their own
// times (2 or 3 samples: the line / parabola); a grid time outside a run stays missing. Rows keep
// their frame numbers, each within half a step of its grid time; time_s becomes the grid.
// Returns false (nothing done) when the times are within the tolerance already or a sample is
// half a step off or more (UniformGrid then refuses them).
bool ResampleOntoUniformGrid(const LandmarkTable& in, double tolerance, LandmarkTable* out, std::string* note) {
  const std::size_t n = in.rows();
  {
    // UniformGrid's own grid (first to last sample): within its tolerance there is nothing to do.
    const double t0 = in.time_s.front(), dt = (in.time_s.back() - t0) / static_cast<double>(n - 1);
    if (!(dt > 0.0) || MaxOffGrid(in.time_s, t0, dt) <= tolerance * dt) return false;
  }
  // The grid: from the first sample (the clip's first output frame, on the ideal grid k/R), with
  // the step fitted to all the sample times (least-squares slope of t_i against i: the last
  // sample is as jittered as the others). Not before the first sample, so not before the clip
  // or its force record.
  double si = 0, st = 0, sii = 0, sit = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i), t = in.time_s[i];
    si += x, st += t, sii += x * x, sit += x * t;
  }
  const double dt = (n * sit - si * st) / (n * sii - si * si), t0 = in.time_s.front();
  const double max_dev = MaxOffGrid(in.time_s, t0, dt);
  if (!(dt > 0.0) || max_dev >= 0.5 * dt) return false;
  for (std::size_t i = 1; i < n; ++i)
    if (!(in.time_s[i] > in.time_s[i - 1])) return false;  // not increasing: UniformGrid says so
  *out = in;
  for (std::size_t i = 0; i < n; ++i) out->time_s[i] = t0 + static_cast<double>(i) * dt;
  for (int l = 0; l < kNumLandmarks; ++l) {
    for (std::vector<double>* col : {&out->x[l], &out->y[l]}) {
      if (col->empty()) continue;
      const std::vector<double> v = *col;  // the samples, at their own times in.time_s
      std::fill(col->begin(), col->end(), kNaN);
      for (const IndexRange& run : FiniteRuns(v)) {
        if (run.size() < 2) continue;  // a lone sample: no spline through it
        const std::size_t a = run.begin, b = run.end - 1;
        const CubicSpline sp(std::span<const double>(in.time_s).subspan(a, run.size()),
                             std::span<const double>(v).subspan(a, run.size()), {SplineBoundary::kNotAKnot, 0.0, 0.0});
        // A grid time is within half a step of its row's time: rows a-1 .. b+1 can fall in the run.
        for (std::size_t i = a > 0 ? a - 1 : 0; i <= b + 1 && i < n; ++i) {
          const double t = out->time_s[i];
          if (t >= in.time_s[a] && t <= in.time_s[b]) (*col)[i] = sp.Value(t);
        }
      }
    }
  }
  *note = Cat("resampled onto a uniform grid of ", dt * 1000.0, " ms: the sample times were up to ", max_dev * 1000.0,
              " ms off it (a video whose frame rate the output rate does not divide: each sample is the frame nearest "
              "to its time); each coordinate interpolated by a cubic spline through the samples at their own times");
  return true;
}

// Walking direction (from the trochanter's mean x velocity, any landmark if none) and the input
// mirrored into the walking frame.
LandmarkTable ToWalkingFrame(const LandmarkTable& lab, const std::string& requested, std::string* direction) {
  LandmarkTable walk = lab;
  if (requested == "auto") {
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
    for (double x : walk.x[li]) {
      if (std::isfinite(x)) {
        if (!std::isfinite(first)) first = x;
        last = x;
      }
    }
    if (!std::isfinite(first) || first == last) {
      throw InputError(Cat("kinematics: cannot detect the walking direction: landmark '", kLandmarkNames[li],
                           "' does not move in x (use --walking-direction)"));
    }
    *direction = last > first ? "left_to_right" : "right_to_left";
  } else {
    *direction = requested;
  }
  if (*direction == "right_to_left") {
    for (auto& xs : walk.x) {
      for (double& v : xs) v = -v;
    }
  }
  return walk;
}

// Zero-lag Butterworth filter of every coordinate (cut-off given or from residual analysis, all
// with options.filter); per-coordinate reports in r->filters, the force filter spec in
// r->force_filter.
void FilterLandmarks(const KinematicsOptions& options, KinematicsResult* r) {
  const ResidualAnalysisOptions residual(options.residual, options.filter);
  const bool band_rule = options.ResidualAnalysisInapplicable(r->sample_rate_hz);
  const double band_top_hz = std::max(options.min_cutoff_hz, options.MaxCutoffHz(r->sample_rate_hz));
  if (!options.filter_landmarks) {
    r->cutoff_rule = "none";
    r->cutoff_rule_note = "landmarks not filtered (exact input)";
  } else if (options.cutoff_hz > 0.0) {
    r->cutoff_rule = "given";
    r->cutoff_rule_note = Cat("every coordinate at the given ", options.cutoff_hz, " Hz");
  } else if (band_rule) {
    r->cutoff_rule = "walking_band_top";
    r->cutoff_rule_note =
        Cat("residual analysis does not apply at ", r->sample_rate_hz, " Hz: its noise band starts at ",
            residual.tail_start_fraction * 0.5 * r->sample_rate_hz, " Hz, inside the walking range (up to ",
            options.max_cutoff_hz, " Hz), so it would cut gait off; every coordinate is filtered at ", band_top_hz,
            " Hz, the top of that range (residual analysis from ",
            2.0 * options.max_cutoff_hz / residual.tail_start_fraction, " Hz sampling up; --cutoff to choose)");
  } else {
    r->cutoff_rule = "residual_analysis";
    r->cutoff_rule_note = Cat("per coordinate by residual analysis, clamped to [", options.min_cutoff_hz, ", ",
                              band_top_hz, "] Hz");
  }
  std::vector<double> cutoffs;
  for (Landmark l : kAllLandmarks) {
    if (!r->landmarks_m.Present(l)) continue;
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<double>& col = axis == 0 ? r->landmarks_m.x[LandmarkIndex(l)] : r->landmarks_m.y[LandmarkIndex(l)];
      CoordinateFilterInfo info;
      info.column = axis == 0 ? LandmarkColumnX(l, "m") : LandmarkColumnY(l, "m");
      std::size_t finite = 0;
      for (double v : col) finite += std::isfinite(v) ? 1 : 0;
      if (finite == 0) throw InputError(Cat("kinematics: column '", info.column, "' has no valid sample"));
      if (!options.filter_landmarks) {
        r->filters.push_back(std::move(info));  // cutoff_hz 0: not filtered
        continue;
      }
      if (options.cutoff_hz > 0.0) {
        info.cutoff_hz = options.cutoff_hz;
      } else {
        // Run also under the band rule: its curve stays in the report, its choice is not used.
        info.residual = ResidualAnalysis(col, r->sample_rate_hz, residual);
        info.residual_cutoff_hz = info.residual.chosen_cutoff_hz;
        if (band_rule) {
          info.cutoff_hz = band_top_hz;
        } else {
          info.cutoff_hz = std::clamp(info.residual_cutoff_hz, options.min_cutoff_hz, band_top_hz);
          info.clamped = info.residual.clamped || info.cutoff_hz != info.residual_cutoff_hz;
        }
      }
      ButterworthOptions fo = options.filter;
      fo.cutoff_hz = info.cutoff_hz;
      FilterReport rep;
      col = ButterworthFiltFilt(col, r->sample_rate_hz, fo, &rep);
      info.short_runs = rep.short_runs;
      cutoffs.push_back(info.cutoff_hz);
      r->filters.push_back(std::move(info));
    }
  }
  r->force_filter = options.filter;
  std::sort(cutoffs.begin(), cutoffs.end());
  r->force_filter.cutoff_hz = cutoffs.empty() ? 0.0 : cutoffs[cutoffs.size() / 2];
}

// The paper's biomodel fit (all six near-side landmarks).
void FitSixLandmarkModel(const KinematicsOptions& options, KinematicsResult* r) {
  const std::size_t n = r->landmarks_m.rows();
  const Model model(false, MedianGeometry(r->landmarks_m, nullptr));
  const ConsistentFitResult fit = FitConsistent(model, r->landmarks_m, options.fit);
  r->fit_ran = true;
  r->fit_residual_rms_m = fit.residual_rms_m_all;
  const Geometry& g = fit.model.geometry();
  r->fitted_lengths_m = {{"hat_m", g.hat_m},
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
        if (!std::isfinite(r->landmarks_m.x[k][i]) || !std::isfinite(r->landmarks_m.y[k][i])) {
          fitted.x[k][i] = fitted.y[k][i] = kNaN;
        }
      }
    }
    r->landmarks_m = std::move(fitted);
    r->consistent_fitted = true;
  }
  r->consistent_fit_note = Cat(options.consistent_fit ? "applied" : "reported only (not applied)", ": ",
                               fit.summary.iterations, " iterations, ", fit.summary.converged ? "converged" : "not converged");
  // The landmark table holds the six near-side landmarks only: the far leg is never tracked
  // here, so the model is the paper's ½HAT + one leg (its dynamic analysis' bodies 1-4).
  r->biomodel = fit.model.Describe();
  for (int s = 0; s < fit.model.num_segments(); ++s) {
    r->biomodel_segments.emplace_back(SegmentName(fit.model.segments()[s].id));
  }
  for (Segment s : {Segment::kFarThigh, Segment::kFarLeg, Segment::kFarFoot}) {
    r->biomodel_absent.push_back(
        {std::string(SegmentName(s)),
         "far leg not tracked (no far_condyle, far_malleolus, far_heel, far_metatarsal landmarks): "
         "the model is ½HAT + near leg, as in the method paper"});
  }
}

// The fit of the segments present (partial chain: kinematics/chain_fit.h).
void FitPartialChain(const KinematicsOptions& options, const BodyModel& body, KinematicsResult* r) {
  if (body.segments().empty()) {
    r->consistent_fit_note = "not run: no segment of the near chain has its landmarks";
    r->biomodel = "none: no segment of the near chain has its landmarks";
    return;
  }
  const ChainFitResult fit = FitChain(body, r->landmarks_m, options.fit);
  r->fit_ran = true;
  r->fit_residual_rms_m = fit.residual_rms_m;
  r->fitted_lengths_m = fit.constants;
  if (options.consistent_fit) {
    r->landmarks_m = fit.landmarks;
    r->consistent_fitted = true;
  }
  r->consistent_fit_note = Cat(options.consistent_fit ? "applied" : "reported only (not applied)",
                               " (segments present only): ", fit.iterations, " iterations, ",
                               fit.converged ? "converged" : "not converged", ", ", fit.frames_fitted,
                               " frames fitted, ", fit.frames_not_fitted, " with a landmark missing kept as filtered");
  std::string list;
  for (const std::string& s : fit.segments) {
    list += (list.empty() ? "" : ", ") + s;
    r->biomodel_segments.push_back(s);
  }
  r->biomodel = Cat("partial chain: ", fit.segments.size(), " segments (", list, "), ",
                    fit.segments.size() - 1 >= 1 ? fit.segments.size() - 1 : 0, " revolute joints at shared landmarks");
  for (const SegmentTopology& t : NearChainTopology()) {
    if (!body.Has(t.id)) r->biomodel_absent.push_back({t.name, "its landmarks are not in the input"});
  }
  for (Segment s : {Segment::kFarThigh, Segment::kFarLeg, Segment::kFarFoot}) {
    r->biomodel_absent.push_back({std::string(SegmentName(s)), "far leg not tracked"});
  }
}

// Derivatives (options.derivatives) of every present landmark.
std::map<std::string, PointTraj> PointDerivatives(const LandmarkTable& t, const std::vector<double>& grid,
                                                  const KinematicsOptions& options) {
  std::map<std::string, PointTraj> pts;
  for (Landmark l : kAllLandmarks) {
    if (!t.Present(l)) continue;
    PointTraj p;
    p.x = ComputeDerivatives(t.x[LandmarkIndex(l)], grid, options.derivatives, options.spline_boundary);
    p.y = ComputeDerivatives(t.y[LandmarkIndex(l)], grid, options.derivatives, options.spline_boundary);
    pts[std::string(LandmarkName(l))] = std::move(p);
  }
  return pts;
}

double MedianDistance(const LandmarkTable& t, const std::string& a, const std::string& b, double* variation) {
  const int ia = LandmarkIndex(*ParseLandmark(a)), ib = LandmarkIndex(*ParseLandmark(b));
  std::vector<double> d(t.rows());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::hypot(t.x[ib][i] - t.x[ia][i], t.y[ib][i] - t.y[ia][i]);
  const double med = Median(d);
  if (variation != nullptr) {
    std::vector<double> dev(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) dev[i] = std::abs(d[i] - med);
    *variation = 1.4826 * Median(dev) / med;  // robust SD (MAD) relative to the median
  }
  return med;
}

// The segment ends and axis of every candidate segment (subject file or table defaults) whose
// landmarks are present; the others in r->missing. Inertial parameters are filled by
// AddInertialParameters once the lengths are known (after the fit).
std::map<std::string, SegmentModel> SegmentGeometry(const Subject& subject, const KinematicsOptions& options,
                                                    const LandmarkTable& filtered, KinematicsResult* r) {
  const auto& table = WinterSegmentTable(options.anthropometry);
  std::set<std::string> names;
  for (const SegmentTopology& t : NearChainTopology()) names.insert(t.name);
  for (const auto& [name, p] : subject.segments) names.insert(name);
  auto known_point = [](const std::string& p) { return ParseLandmark(p).has_value() || p.rfind("far_", 0) == 0; };
  std::map<std::string, SegmentModel> out;
  for (const std::string& name : names) {
    SegmentModel m;
    m.name = name;
    const SegmentTopology* topo = TopologyByName(name);
    if (topo != nullptr) m.id = topo->id;
    const auto sub = subject.segments.find(name);
    const auto tab = table.find(name);
    if (sub != subject.segments.end()) {
      m.proximal = sub->second.proximal;
      m.distal = sub->second.distal;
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
    // The table's axis (fixed per segment name) when its landmarks are there; else the segment's
    // own line, oriented like it (a partial chain, e.g. a foot malleolus -> metatarsal without a heel).
    const bool default_axis =
        topo != nullptr && PointPresent(filtered, topo->axis_from) && PointPresent(filtered, topo->axis_to);
    if (default_axis) {
      m.axis_from = topo->axis_from;
      m.axis_to = topo->axis_to;
    } else if (topo == nullptr || topo->axis_distal_to_proximal) {
      m.axis_from = m.distal;
      m.axis_to = m.proximal;
    } else {
      m.axis_from = m.proximal;
      m.axis_to = m.distal;
    }
    std::string missing_point;
    for (const std::string& p : {m.proximal, m.distal, m.axis_from, m.axis_to}) {
      if (!PointPresent(filtered, p) && missing_point.empty()) missing_point = p;
    }
    if (!missing_point.empty()) {
      r->missing.push_back({name, Cat("landmark '", missing_point, "' not in the input")});
      continue;
    }
    double variation = 0.0;
    if (!(MedianDistance(filtered, m.proximal, m.distal, &variation) > 0.0)) {
      r->missing.push_back({name, Cat("no frame with both '", m.proximal, "' and '", m.distal, "'")});
      continue;
    }
    r->length_variation[name] = variation;
    out[name] = m;
  }
  return out;
}

// Lengths (subject file, else median of the final landmarks) and mass, CM, inertia (subject file,
// else the anthropometric table scaled by body mass and length).
void AddInertialParameters(const Subject& subject, const KinematicsOptions& options, const LandmarkTable& final_m,
                           std::map<std::string, SegmentModel>* segs) {
  const auto& table = WinterSegmentTable(options.anthropometry);
  const std::string table_name(AnthropometricTableName(options.anthropometry));
  for (auto& [name, m] : *segs) {
    const auto sub = subject.segments.find(name);
    const auto tab = table.find(name);
    const SegmentParameters* sp = sub != subject.segments.end() ? &sub->second : nullptr;
    std::vector<std::string> from_subject;
    if (sp && sp->length_m) {
      m.length_m = *sp->length_m;
      from_subject.push_back("length_m");
    } else {
      m.length_m = MedianDistance(final_m, m.proximal, m.distal, nullptr);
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
  }
}

// Angle, angular velocity / acceleration of the axis and CM position / velocity / acceleration.
SegmentKinematics KinematicsOfSegment(const SegmentModel& m, const std::map<std::string, PointTraj>& pts) {
  const PointTraj& P = pts.at(m.proximal);
  const PointTraj& D = pts.at(m.distal);
  const PointTraj& A = pts.at(m.axis_from);
  const PointTraj& B = pts.at(m.axis_to);
  const std::size_t n = P.x.p.size();
  const double f = m.com_from_proximal_m / m.length_m;
  SegmentKinematics k;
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
  return k;
}

// Joint angles of body_model.h's definitions (NaN where a segment is missing), each brought into
// (-pi, pi] around its median (an unwrapped segment angle a full turn off must not shift it).
void ComputeJointAngles(KinematicsResult* r) {
  const std::size_t n = r->time_s.size();
  for (const JointAngleDefinition& d : JointAngleDefinitions()) {
    std::vector<double> v(n, kNaN);
    const auto a = r->segments.find(std::string(SegmentName(d.a)));
    const auto b = r->segments.find(std::string(SegmentName(d.b)));
    if (a != r->segments.end() && b != r->segments.end()) {
      for (std::size_t i = 0; i < n; ++i) v[i] = JointAngle(d, a->second.angle_rad[i], b->second.angle_rad[i]);
    }
    // The median into (-pi, pi], and every sample to within pi of the median: a joint's range is
    // well under a turn, so a sample a turn away is the same angle (segment angles that wrapped
    // at +-pi on different frames), not 345 deg of dorsiflexion.
    const double med = Median(v);
    if (std::isfinite(med)) {
      const double turn = 2.0 * std::numbers::pi;
      const double centre = med - turn * std::round(med / turn);
      for (double& x : v)
        if (std::isfinite(x)) x -= turn * std::round((x - centre) / turn);
    }
    r->joint_angles_rad[d.name] = std::move(v);
  }
}

// Cycle-normalised curves between consecutive near heel strikes (from forces when there are
// two, else from kinematics).
void NormaliseCycles(const std::vector<double>& grid, const KinematicsOptions& options, KinematicsResult* r) {
  const std::size_t n = grid.size();
  const double dt = grid.size() > 1 ? grid[1] - grid[0] : 0.0;
  std::vector<double> hs;
  for (const char* src : {"forces", "kinematics"}) {
    hs.clear();
    for (const GaitEvent& e : r->events) {
      if (e.type == "heel_strike" && e.side == "near" && e.source == src) hs.push_back(e.time_s);
    }
    if (hs.size() >= 2) break;
  }
  std::map<std::string, const std::vector<double>*> curves;
  for (const auto& [name, v] : r->joint_angles_rad) curves[name] = &v;
  for (const auto& [name, k] : r->segments) curves[name + "_angle"] = &k.angle_rad;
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
    r->cycles.push_back(std::move(cy));
  }
}

// Warnings when the markers are far from rigid (what the fit or no-fit then does to the loads).
void RigidityWarnings(const KinematicsOptions& options, KinematicsResult* r) {
  if (r->fit_ran && r->fit_residual_rms_m > options.warn_fit_residual_m) {
    r->warnings.push_back(Cat("consistent fit residual ", r->fit_residual_rms_m * 1000.0, " mm RMS exceeds ",
                              options.warn_fit_residual_m * 1000.0,
                              " mm: the markers move on the bones (soft-tissue artefact); joint centres, "
                              "segment accelerations and hence joint moments carry that error, the hip most"));
  }
  for (const auto& [name, v] : r->length_variation) {
    if (v > options.warn_length_variation) {
      r->warnings.push_back(Cat(name, " marker-to-marker length varies ", v * 100.0, " % (robust SD) over the clip (> ",
                                options.warn_length_variation * 100.0,
                                " %): the markers are far from rigid; ",
                                r->consistent_fitted ? "the rigid fit moves them onto a constant length"
                                                     : "the unfitted markers carry the sliding into the segment's CM",
                                ", which changes the inertial terms of the joint moments above that segment"));
    }
  }
}

// A joint angle beyond what the joint can reach says that a marker is wrong on those frames (a
// tracker's wrong-but-tracked marker, a swapped label), not the body. Ranges: the active ranges of
// motion (AAOS: hip extension 30 / flexion 120 deg; knee hyperextension ~10 / flexion ~140; ankle
// plantarflexion 50 / dorsiflexion 20), each end widened by 20 deg for skin markers and for the
// offsets of the marker-based angle definitions (docs/conventions.md).
struct JointRange {
  const char* name;
  double min_deg, max_deg;
};
constexpr std::array<JointRange, 3> kJointRangeDeg = {
    {{"hip_flexion", -50.0, 140.0}, {"knee_flexion", -30.0, 160.0}, {"ankle_dorsiflexion", -70.0, 40.0}}};

void JointRangeWarnings(KinematicsResult* r) {
  for (const JointRange& j : kJointRangeDeg) {
    const auto it = r->joint_angles_rad.find(j.name);
    if (it == r->joint_angles_rad.end()) continue;
    int count = 0;
    std::size_t worst = 0;
    double worst_excess = 0.0;
    for (std::size_t i = 0; i < it->second.size(); ++i) {
      const double deg = it->second[i] * kRadToDeg;
      if (!std::isfinite(deg)) continue;
      const double excess = std::max(j.min_deg - deg, deg - j.max_deg);
      if (excess <= 0.0) continue;
      ++count;
      if (excess > worst_excess) worst_excess = excess, worst = i;
    }
    if (count == 0) continue;
    r->joint_angles_outside_range[j.name] = count;
    r->warnings.push_back(Cat(j.name, " ", std::lround(it->second[worst] * kRadToDeg), " deg at frame ", r->frame[worst],
                              " (", count, " frame", count == 1 ? "" : "s", " outside ", j.min_deg, "..", j.max_deg,
                              " deg, beyond what the joint can reach): a marker is probably wrong there; check the "
                              "tracking's flags for those frames"));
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
  LandmarkTable resampled;
  const LandmarkTable& input =
      ResampleOntoUniformGrid(input_m_lab, options.uniform_time_tolerance, &resampled, &r.time_grid_note) ? resampled
                                                                                                       : input_m_lab;
  r.frame = input.frame;
  r.time_s = input.time_s;
  const std::vector<double> grid = UniformGrid(r.time_s, options.uniform_time_tolerance, &r.sample_rate_hz);
  r.double_pass_correction = options.filter.double_pass_correction;
  r.pad_mode = PadModeName(options.filter.pad);
  r.derivative_method = DerivativeMethodName(options.derivatives);
  r.spline_boundary = SplineBoundaryName(options.spline_boundary);

  r.landmarks_m = ToWalkingFrame(input, options.walking_direction, &r.walking_direction);
  FilterLandmarks(options, &r);
  std::map<std::string, SegmentModel> segs = SegmentGeometry(subject, options, r.landmarks_m, &r);

  r.consistent_fit_note = "not requested";
  r.biomodel = "none: the consistent fit was not requested";
  if (options.consistent_fit || options.report_consistent_fit) {
    bool all = true;
    for (Landmark l : kAllLandmarks) all = all && r.landmarks_m.Present(l);
    if (all) {
      FitSixLandmarkModel(options, &r);
    } else {
      FitPartialChain(options, BodyModel(segs), &r);
    }
  }

  const std::map<std::string, PointTraj> pts = PointDerivatives(r.landmarks_m, grid, options);
  AddInertialParameters(subject, options, r.landmarks_m, &segs);
  for (const auto& [name, m] : segs) {
    r.segments[name] = KinematicsOfSegment(m, pts);
    r.model[name] = m;
  }
  ComputeJointAngles(&r);

  DetectEventsFromKinematics(r.time_s, r.frame, pts, &r.events);
  if (forces != nullptr) DetectEventsFromForces(*forces, r.time_s, r.frame, options.force_threshold_n, &r.events);
  std::stable_sort(r.events.begin(), r.events.end(),
                   [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });
  NormaliseCycles(grid, options, &r);
  RigidityWarnings(options, &r);
  JointRangeWarnings(&r);
  return r;
}

}  // namespace sagitta
