#include "pipeline/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/io.h"
#include "core/landmarks.h"
#include "core/time_series.h"
#include "pipeline/pipeline.h"

namespace sagitta {
namespace fs = std::filesystem;
using nlohmann::json;

void HtmlReportOptions::Check() const {
  if (!fs::is_regular_file(chart_js)) {
    throw InputError(Cat(chart_js.string(), ": Chart.js not found; report.html inlines it from Debian's "
                                            "libjs-chart.js (apt-get install libjs-chart.js, or bash scripts/setup.sh)"));
  }
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string Fmt(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Relative path for links (generic form, inside `out`).
std::string Rel(const fs::path& out, const fs::path& p) { return fs::relative(p, out).generic_string(); }

// A small CSV reader for the reference tables (our own copies in testdata/): header + numbers,
// non-numeric cells as NaN, text cells kept by column.
struct RefTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
  double Num(std::size_t r, int c) const {
    if (c < 0 || static_cast<std::size_t>(c) >= rows[r].size()) return kNaN;
    const std::string& s = rows[r][static_cast<std::size_t>(c)];
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    return (end != s.c_str() && *end == '\0') ? v : kNaN;
  }
};

std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::optional<RefTable> ReadRef(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  RefTable t;
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  t.header = SplitComma(line);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) t.rows.push_back(SplitComma(line));
  }
  return t;
}

// A reference curve over the cycle (0..100 %, 101 points) with an optional SD.
struct RefCurve {
  std::vector<double> mean, sd;  // sd empty = a single curve
  std::string label;
};

// Winter's Appendix A stride: heel contacts (HCR) at frames 28 and 97, timed by Table A.4 (A.7
// has no frame 97; all tables share the clock).
std::optional<std::pair<double, double>> WinterStride(const fs::path& winter_dir) {
  const auto t = ReadRef(winter_dir / "winter_A4_joint_angular_kinematics.flat.csv");
  if (!t) return std::nullopt;
  const int cf = t->Col("frame"), ct = t->Col("time_s");
  double t28 = kNaN, t97 = kNaN;
  for (std::size_t r = 0; r < t->rows.size(); ++r) {
    if (t->Num(r, cf) == 28) t28 = t->Num(r, ct);
    if (t->Num(r, cf) == 97) t97 = t->Num(r, ct);
  }
  if (!std::isfinite(t28) || !std::isfinite(t97)) return std::nullopt;
  return std::make_pair(t28, t97);
}

std::optional<RefCurve> WinterCurve(const fs::path& file, const std::string& column, double scale,
                                    const std::string& label) {
  const auto stride = WinterStride(file.parent_path());
  const auto t = ReadRef(file);
  if (!t || !stride) return std::nullopt;
  const int ct = t->Col("time_s"), cv = t->Col(column);
  if (ct < 0 || cv < 0) return std::nullopt;
  std::vector<double> time, val;
  for (std::size_t r = 0; r < t->rows.size(); ++r) {
    const double tt = t->Num(r, ct);
    if (!std::isfinite(tt)) continue;
    time.push_back(tt);
    val.push_back(scale * t->Num(r, cv));
  }
  RefCurve c;
  c.mean = NormaliseToCycle(time, val, stride->first, stride->second, 101);
  c.label = label;
  return c;
}

// Schwartz 2008, Free speed, rows of `variable`, 0..100 % in 2 % steps -> 101 points.
std::optional<RefCurve> SchwartzCurve(const fs::path& file, const std::string& variable, double scale,
                                      const std::string& label) {
  const auto t = ReadRef(file);
  if (!t) return std::nullopt;
  const int cvar = t->Col("variable"), cp = t->Col("pct_gait_cycle"), cm = t->Col("Free_mean"), cs = t->Col("Free_sd");
  if (cvar < 0 || cp < 0 || cm < 0 || cs < 0) return std::nullopt;
  std::vector<double> pct, mean, sd;
  for (std::size_t r = 0; r < t->rows.size(); ++r) {
    if (t->rows[r][static_cast<std::size_t>(cvar)] != variable) continue;
    pct.push_back(t->Num(r, cp));
    mean.push_back(scale * t->Num(r, cm));
    sd.push_back(std::fabs(scale * t->Num(r, cs)));
  }
  if (pct.size() < 2) return std::nullopt;
  RefCurve c;
  c.label = label;
  for (int i = 0; i <= 100; ++i) {
    c.mean.push_back(InterpolateLinear(pct, mean, i));
    c.sd.push_back(InterpolateLinear(pct, sd, i));
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Chart specs (rendered by the page's script with Chart.js).

json Points(const std::vector<double>& x, const std::vector<double>& y) {
  json a = json::array();
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    a.push_back({{"x", x[i]}, {"y", std::isfinite(y[i]) ? json(y[i]) : json(nullptr)}});
  }
  return a;
}

json Line(const std::string& label, const std::vector<double>& x, const std::vector<double>& y,
          const std::string& colour, double width = 1.5, bool dashed = false) {
  json d = {{"label", label}, {"data", Points(x, y)}, {"color", colour}, {"width", width}};
  if (dashed) d["dash"] = {6, 4};
  return d;
}

// A band: two datasets, the upper filled down to the lower (Chart.js filler, fill: '-1').
void Band(json& datasets, const std::string& label, const std::vector<double>& x, const std::vector<double>& lo,
          const std::vector<double>& hi, const std::string& fill) {
  json a = Line("_" + label + " (low)", x, lo, "rgba(0,0,0,0)", 0);
  json b = Line(label, x, hi, "rgba(0,0,0,0)", 0);
  b["fill"] = "-1";
  b["bg"] = fill;
  datasets.push_back(a);
  datasets.push_back(b);
}

struct Page {
  std::ostringstream html;
  json charts = json::array();
  int next = 0;
  void Chart(const std::string& title, const std::string& x, const std::string& y, json datasets,
             const std::string& type = "line", int w = 560, int h = 300, json extra = json::object()) {
    const std::string id = "chart" + std::to_string(charts.size());
    html << "<div class=\"plot\"><canvas id=\"" << id << "\" width=\"" << w << "\" height=\"" << h
         << "\"></canvas></div>\n";
    json c = {{"id", id}, {"title", title}, {"x", x}, {"y", y}, {"type", type}, {"datasets", std::move(datasets)}};
    c.update(extra);
    charts.push_back(std::move(c));
  }
};

const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::vector<double> Percent() {
  std::vector<double> p(101);
  for (int i = 0; i <= 100; ++i) p[static_cast<std::size_t>(i)] = i;
  return p;
}

// Cycles of a time series, each normalised; mean and SD over the cycles per point.
struct CycleSet {
  std::vector<std::vector<double>> cycles;
  std::vector<double> mean, sd;
};

CycleSet Cycles(const KinematicsResult& kin, const std::vector<double>& time, const std::vector<double>& v,
                const std::vector<bool>* use = nullptr) {
  CycleSet s;
  for (std::size_t k = 0; k < kin.cycles.size(); ++k) {
    if (use != nullptr && !(*use)[k]) continue;
    s.cycles.push_back(NormaliseToCycle(time, v, kin.cycles[k].start_s, kin.cycles[k].end_s, 101));
  }
  s.mean.assign(101, kNaN);
  s.sd.assign(101, kNaN);
  for (std::size_t i = 0; i < 101; ++i) {
    double sum = 0, sq = 0;
    int n = 0;
    for (const auto& c : s.cycles) {
      if (std::isfinite(c[i])) {
        sum += c[i];
        sq += c[i] * c[i];
        ++n;
      }
    }
    if (n == 0) continue;
    s.mean[i] = sum / n;
    s.sd[i] = n > 1 ? std::sqrt(std::max(0.0, (sq - sum * sum / n) / (n - 1))) : kNaN;
  }
  return s;
}

void CycleChart(Page& page, const std::string& title, const std::string& unit, const CycleSet& s,
                const std::optional<RefCurve>& winter, const std::optional<RefCurve>& norm) {
  const std::vector<double> pct = Percent();
  json ds = json::array();
  if (norm) {
    std::vector<double> lo(101), hi(101);
    for (std::size_t i = 0; i < 101; ++i) {
      lo[i] = norm->mean[i] - norm->sd[i];
      hi[i] = norm->mean[i] + norm->sd[i];
    }
    Band(ds, norm->label, pct, lo, hi, "rgba(120,120,120,0.18)");
  }
  if (s.cycles.size() > 1) {
    std::vector<double> lo(101), hi(101);
    for (std::size_t i = 0; i < 101; ++i) {
      lo[i] = s.mean[i] - s.sd[i];
      hi[i] = s.mean[i] + s.sd[i];
    }
    Band(ds, "this trial: mean ± SD", pct, lo, hi, "rgba(31,119,180,0.20)");
  }
  for (std::size_t k = 0; k < s.cycles.size(); ++k) {
    ds.push_back(Line("cycle " + std::to_string(k + 1), pct, s.cycles[k], kColours[(k + 1) % 8], 1.0));
  }
  if (s.cycles.size() > 1) ds.push_back(Line("this trial: mean", pct, s.mean, "#1f77b4", 2.5));
  if (winter) ds.push_back(Line(winter->label, pct, winter->mean, "#000000", 1.5, true));
  page.Chart(title, "gait cycle (%)", unit, ds);
}

// Tracker flags are "<reason>:<landmark>[(details)]", e.g. "filled:trochanter(from shoulder+condyle)".
// Cycles whose stance was on the force plate: at least half of the frames in the first 60 % of
// the cycle have contact. Loads of the other cycles' stance lack the ground force.
std::vector<bool> KineticCycles(const KinematicsResult& kin, const dynamics::DynamicsResult& d) {
  std::vector<bool> use;
  for (const auto& c : kin.cycles) {
    int n = 0, contact = 0;
    for (std::size_t i = 0; i < d.time_s.size() && i < d.stance.size(); ++i) {
      if (d.time_s[i] < c.start_s || d.time_s[i] > c.start_s + 0.6 * (c.end_s - c.start_s)) continue;
      ++n;
      contact += d.stance[i];
    }
    use.push_back(n > 0 && 2 * contact >= n);
  }
  return use;
}

int LandmarkOfFlag(const std::string& flag) {
  const auto colon = flag.find(':');
  if (colon == std::string::npos) return -1;
  const auto paren = flag.find('(', colon);
  const auto l = ParseLandmark(flag.substr(colon + 1, paren == std::string::npos ? std::string::npos : paren - colon - 1));
  return l ? static_cast<int>(LandmarkIndex(*l)) : -1;
}

// The overlay image of a frame, if written (tracker: frame_<frame 6 digits>_t<time>s.jpg).
std::map<long long, fs::path> OverlayImages(const fs::path& dir) {
  std::map<long long, fs::path> m;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return m;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    long long f = 0;
    if (n.rfind("frame_", 0) == 0 && e.path().extension() == ".jpg" && std::sscanf(n.c_str(), "frame_%lld_", &f) == 1) {
      m[f] = e.path();
    }
  }
  return m;
}

std::vector<fs::path> FilesIn(const fs::path& dir, const std::vector<std::string>& exts) {
  std::vector<fs::path> v;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return v;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string x = e.path().extension().string();
    if (std::find(exts.begin(), exts.end(), x) != exts.end()) v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

std::string ReadTrackVerdict(const fs::path& out) {
  const fs::path p = out / "track" / "track.json";
  if (!fs::exists(p)) return "";
  try {
    const json j = ReadJsonFile(p);
    if (j.contains("verdict") && j["verdict"].is_string()) return j["verdict"].get<std::string>();
    if (j.contains("verdict") && j["verdict"].is_object() && j["verdict"].contains("verdict"))
      return j["verdict"]["verdict"].get<std::string>();
  } catch (const std::exception&) {
  }
  return "";
}

// Near-foot stance intervals from the gait events: heel strike -> next toe-off.
std::vector<std::pair<double, double>> StanceIntervals(const KinematicsResult& kin) {
  std::vector<GaitEvent> ev;
  for (const GaitEvent& e : kin.events)
    if (e.side == "near" && e.source == "kinematics") ev.push_back(e);
  std::sort(ev.begin(), ev.end(), [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });
  std::vector<std::pair<double, double>> s;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (ev[i].type != "heel_strike") continue;
    for (std::size_t k = i + 1; k < ev.size(); ++k) {
      if (ev[k].type == "toe_off") {
        s.emplace_back(ev[i].time_s, ev[k].time_s);
        break;
      }
      if (ev[k].type == "heel_strike") break;
    }
  }
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<double> NormaliseToCycle(const std::vector<double>& time_s, const std::vector<double>& values,
                                     double start_s, double end_s, int points) {
  std::vector<double> out(static_cast<std::size_t>(std::max(points, 0)), kNaN);
  if (points < 2 || !(end_s > start_s)) return out;
  for (int i = 0; i < points; ++i) {
    const double t = start_s + (end_s - start_s) * i / (points - 1);
    out[static_cast<std::size_t>(i)] = InterpolateLinear(time_s, values, t);
  }
  return out;
}

GaitParameters ComputeGaitParameters(const KinematicsResult& kin) {
  GaitParameters g;
  const LandmarkTable& lm = kin.landmarks_m;
  g.cycles = static_cast<int>(kin.cycles.size());
  std::vector<double> strides, lengths, stance;
  const bool heel = lm.Present(Landmark::kHeel);
  std::vector<GaitEvent> toe_offs, far_strikes;
  for (const GaitEvent& e : kin.events) {
    if (e.source != "kinematics") continue;
    if (e.side == "near" && e.type == "toe_off") toe_offs.push_back(e);
    if (e.side == "far" && e.type == "heel_strike") far_strikes.push_back(e);
  }
  for (const auto& c : kin.cycles) {
    const double T = c.end_s - c.start_s;
    if (!(T > 0)) continue;
    strides.push_back(T);
    if (heel) {
      const double a = InterpolateLinear(lm.time_s, lm.x[LandmarkIndex(Landmark::kHeel)], c.start_s);
      const double b = InterpolateLinear(lm.time_s, lm.x[LandmarkIndex(Landmark::kHeel)], c.end_s);
      if (std::isfinite(a) && std::isfinite(b)) lengths.push_back(b - a);
    }
    for (const GaitEvent& e : toe_offs) {
      if (e.time_s > c.start_s && e.time_s < c.end_s) {
        stance.push_back(100.0 * (e.time_s - c.start_s) / T);
        break;
      }
    }
  }
  auto mean = [](const std::vector<double>& v) {
    if (v.empty()) return kNaN;
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  g.stride_time_s = mean(strides);
  g.cadence_steps_per_min = 120.0 / g.stride_time_s;
  g.stride_length_m = mean(lengths);
  g.stance_percent = mean(stance);
  if (std::isfinite(g.stride_length_m) && std::isfinite(g.stride_time_s)) {
    g.speed_mps = g.stride_length_m / g.stride_time_s;
  } else if (lm.Present(Landmark::kTrochanter)) {
    // No full cycle: the trochanter's mean forward speed over its tracked span.
    const auto& x = lm.x[LandmarkIndex(Landmark::kTrochanter)];
    std::size_t a = x.size(), b = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isfinite(x[i])) {
        a = std::min(a, i);
        b = i;
      }
    }
    if (a < b) g.speed_mps = (x[b] - x[a]) / (lm.time_s[b] - lm.time_s[a]);
    g.notes.push_back("no full gait cycle: speed from the trochanter's mean forward velocity");
  }
  if (strides.empty()) g.notes.push_back("no full gait cycle (near heel strike to the next): stride figures n/a");
  if (stance.empty() && !strides.empty()) g.notes.push_back("no near toe-off inside a cycle: stance % n/a");
  // Step length: the far heel at the far heel strike minus the near heel then (needs the far leg).
  if (far_strikes.empty() || !heel) {
    g.notes.push_back("step length needs the far foot, which is not tracked (stride length / 2 if the gait is "
                      "symmetric)");
  }
  return g;
}

std::vector<std::string> ReportWarnings(const PipelineReport& rep, const dynamics::ForceRecord* forces,
                                        const dynamics::ForceOptions& fo) {
  std::vector<std::string> w;
  const KinematicsResult& kin = rep.kinematics;
  const std::string verdict = ReadTrackVerdict(rep.out);
  // The tracker's own warnings (a landmark tracked without, a camera that moved, video timing).
  const std::vector<std::string> tw = TrackWarnings(rep.track);
  if (verdict == "review" || verdict == "failed") {
    // Why, in the tracker's words (its first reasons; all of them are in track.json), less those
    // that are also its warnings (listed next).
    std::string why;
    int listed = 0;
    for (const std::string& r : rep.track.verdict_reasons) {
      if (listed == 3) break;
      if (std::find(tw.begin(), tw.end(), r) != tw.end()) continue;
      why += (listed++ ? "; " : ": ") + r;
    }
    w.push_back(Cat("The tracker asks for a review of this clip (verdict '", verdict, "'", why,
                    "): look at the flagged frames below before trusting the results."));
  }
  for (const std::string& t : tw) w.push_back("Tracking: " + t + ".");
  // Markers missing or gap-filled while the foot is on the ground.
  const auto stances = StanceIntervals(kin);
  for (Landmark l : kAllLandmarks) {
    if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
    for (const auto& [a, b] : stances) {
      int lost = 0, filled = 0;
      for (const TrackedFrame& f : rep.track.frames) {
        if (f.time_s < a || f.time_s > b) continue;
        const MarkerStatus st = f.points[LandmarkIndex(l)].status;
        lost += st == MarkerStatus::kLost;
        filled += st == MarkerStatus::kFilled;
      }
      if (lost + filled > 0) {
        w.push_back(Cat("The ", LandmarkName(l), " marker was ", lost ? Cat("lost in ", lost, " frame(s)") : "",
                        lost && filled ? " and " : "", filled ? Cat("gap-filled in ", filled, " frame(s)") : "",
                        " during the stance from ", Fmt(a), " s to ", Fmt(b),
                        " s: joint loads in that stance rest on interpolated or missing positions."));
      }
    }
  }
  // The kinematics' own rigidity warnings (fit residual, marker-to-marker length variation).
  for (const std::string& k : kin.warnings) w.push_back("Kinematics: " + k + ".");
  for (const CoordinateFilterInfo& f : kin.filters) {
    if (f.clamped) {
      w.push_back(Cat("The cut-off of ", f.column, " was clamped: residual analysis chose ",
                      Fmt(f.residual_cutoff_hz, 1), " Hz, ", Fmt(f.cutoff_hz, 1),
                      " Hz was used (the allowed range is --min-cutoff..--max-cutoff)."));
    }
  }
  if (forces != nullptr && !forces->time_s.empty() && !kin.time_s.empty()) {
    const double f0 = forces->time_s.front() + fo.time_offset_s, f1 = forces->time_s.back() + fo.time_offset_s;
    const double k0 = kin.time_s.front(), k1 = kin.time_s.back();
    if (f0 > k0 + 1e-9 || f1 < k1 - 1e-9) {
      w.push_back(Cat("The force record (", Fmt(f0), "–", Fmt(f1), " s on the video's clock) does not cover the "
                      "whole clip (", Fmt(k0), "–", Fmt(k1), " s): frames outside it get no ground force."));
    }
    if (rep.dynamics && rep.dynamics->force_report.contact_frames == 0) {
      w.push_back("No frame has foot contact on the force plate: the joint loads are swing-phase only. Check "
                  "--force-time-offset and --contact-threshold.");
    }
  }
  if (kin.cycles.empty()) {
    w.push_back("No full gait cycle (near heel strike to the next) in the clip: cycle plots are empty.");
  }
  for (const MissingSegment& m : kin.missing) w.push_back(Cat("Segment ", m.name, " not computed: ", m.reason, "."));
  if (rep.dynamics) {
    for (const auto& j : rep.dynamics->joints) {
      if (!j.computed) w.push_back(Cat("No ", j.name, " loads: ", j.note, "."));
    }
  }
  return w;
}

json TrialSummary(const PipelineReport& rep, dynamics::MomentConvention convention) {
  const KinematicsResult& kin = rep.kinematics;
  const GaitParameters g = ComputeGaitParameters(kin);
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  auto curve = [&](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  json s = {{"verdict", ReadTrackVerdict(rep.out)},
            {"frames", rep.track.frames.size()},
            {"rate_hz", rep.track.rate_hz},
            {"walking_direction", kin.walking_direction},
            {"cycles", g.cycles},
            {"stride_time_s", num(g.stride_time_s)},
            {"cadence_steps_per_min", num(g.cadence_steps_per_min)},
            {"speed_mps", num(g.speed_mps)},
            {"stride_length_m", num(g.stride_length_m)},
            {"stance_percent", num(g.stance_percent)},
            {"fit_residual_mm", kin.fit_ran ? num(1000 * kin.fit_residual_rms_m) : json(nullptr)},
            {"warnings", rep.warnings.size()},
            {"convention", dynamics::MomentConventionName(convention)}};
  json curves = json::object();
  const std::pair<const char*, const char*> angles[] = {
      {"hip_flexion", "hip"}, {"knee_flexion", "knee"}, {"ankle_dorsiflexion", "ankle"}};
  for (const auto& [key, joint] : angles) {
    const auto it = kin.joint_angles_rad.find(key);
    if (it == kin.joint_angles_rad.end()) continue;
    std::vector<double> deg(it->second.size());
    for (std::size_t i = 0; i < deg.size(); ++i) deg[i] = it->second[i] * 180.0 / M_PI;
    curves[std::string(joint) + "_angle_deg"] = curve(Cycles(kin, kin.time_s, deg).mean);
  }
  if (rep.dynamics) {
    const std::vector<bool> kinetic = KineticCycles(kin, *rep.dynamics);
    int n_kinetic = 0;
    for (bool b : kinetic) n_kinetic += b;
    s["kinetic_cycles"] = n_kinetic;
    const double sign[3] = {-1, 1, -1};  // clinical = sign * Winter (ankle, knee, hip)
    for (std::size_t j = 0; j < 3; ++j) {
      const dynamics::JointSeries& js = rep.dynamics->joints[j];
      if (!js.computed) continue;
      const double sg = convention == dynamics::MomentConvention::kClinical ? sign[j] : 1.0;
      std::vector<double> m(js.moment_Nm.size());
      double peak = 0;
      for (std::size_t i = 0; i < m.size(); ++i) {
        m[i] = sg * js.moment_Nm[i];
        if (std::isfinite(m[i]) && std::fabs(m[i]) > std::fabs(peak)) peak = m[i];
      }
      s[js.name + "_peak_moment_Nm"] = peak;
      curves[js.name + "_moment_Nm"] = curve(Cycles(kin, rep.dynamics->time_s, m, &kinetic).mean);
      curves[js.name + "_power_W"] = curve(Cycles(kin, rep.dynamics->time_s, js.power_W, &kinetic).mean);
    }
  }
  s["curves"] = curves;
  return s;
}

fs::path WriteHtmlReport(const fs::path& out, const PipelineReport& rep, const HtmlReportOptions& options) {
  options.Check();
  const KinematicsResult& kin = rep.kinematics;
  Page page;
  std::ostringstream& h = page.html;
  const GaitParameters gait = ComputeGaitParameters(kin);
  const fs::path winter = options.reference_dir / "winter";
  const fs::path norms = options.reference_dir / "norms";
  std::vector<std::string> ref_notes;

  // Summary.
  double body_mass = rep.dynamics ? rep.dynamics->body_mass_kg : kNaN;
  h << "<h1>sagitta trial report</h1>\n<section id=\"summary\"><h2>Summary</h2><table>";
  h << "<tr><th>clip</th><td>" << Esc(rep.track.video.filename().string()) << " (" << rep.track.frames.size()
    << " frames at " << Fmt(rep.track.rate_hz, 2) << " Hz)</td></tr>";
  h << "<tr><th>walking direction</th><td>" << (rep.track.right_to_left ? "right to left" : "left to right")
    << "</td></tr>";
  if (std::isfinite(body_mass)) h << "<tr><th>subject body mass</th><td>" << Fmt(body_mass, 1) << " kg</td></tr>";
  h << "<tr><th>gait cycles</th><td>" << kin.cycles.size() << "</td></tr>";
  const std::string verdict = ReadTrackVerdict(out);
  if (!verdict.empty()) h << "<tr><th>tracker verdict</th><td>" << Esc(verdict) << "</td></tr>";
  h << "<tr><th>moments</th><td>" << Esc(dynamics::MomentConventionName(options.convention))
    << " convention"
    << (options.convention == dynamics::MomentConvention::kWinter
            ? " (on the distal segment, counter-clockwise +: ankle &lt; 0 plantarflexor, knee &gt; 0 extensor, hip &lt; 0 extensor)"
            : " (internal moments, extensor / plantarflexor +)")
    << "</td></tr>";
  h << "</table>\n";
  h << "<p>Files: <a href=\"run.json\">run.json</a> (options and input hashes) · <a href=\"report.md\">report.md</a>";
  for (const char* f : {"track/landmarks_px.csv", "kinematics/angles.csv", "dynamics/joint_loads.csv",
                        "export/markers.trc", "export/angles.mot", "export/grf.mot", "export/external_loads.xml"}) {
    if (fs::exists(out / f)) h << " · <a href=\"" << f << "\">" << f << "</a>";
  }
  h << "</p></section>\n";

  // Warnings.
  h << "<section id=\"warnings\"><h2>Warnings</h2>";
  if (rep.warnings.empty()) {
    h << "<p>None.</p>";
  } else {
    h << "<ul class=\"warn\">";
    for (const std::string& s : rep.warnings) h << "<li>" << Esc(s) << "</li>";
    h << "</ul>";
  }
  for (const std::string& n : rep.notes) h << "<p class=\"note\">Note: " << Esc(n) << "</p>";
  h << "</section>\n";

  // Tracking quality.
  h << "<section id=\"tracking\"><h2>Tracking quality</h2><table><tr><th>landmark</th><th>tracked %</th>"
       "<th>filled %</th><th>lost %</th><th>mean confidence</th><th>flagged frames</th></tr>";
  // Per landmark: flagged frames with their reasons; "lost" last (mostly a marker out of view at
  // the clip's ends), so the thumbnails show gap fills and partial occlusions first.
  struct Flagged {
    long long frame;
    std::string reasons;
    bool lost_only;
  };
  std::array<std::vector<Flagged>, kNumLandmarks> flagged;
  std::vector<long long> flagged_any;
  for (const TrackedFrame& f : rep.track.frames) {
    std::array<std::string, kNumLandmarks> reasons;
    std::array<bool, kNumLandmarks> lost_only;
    lost_only.fill(true);
    for (const std::string& fl : f.flags) {
      const int l = LandmarkOfFlag(fl);
      if (l < 0) continue;
      auto& r = reasons[static_cast<std::size_t>(l)];
      r += (r.empty() ? "" : "; ") + fl;
      lost_only[static_cast<std::size_t>(l)] = lost_only[static_cast<std::size_t>(l)] && fl.rfind("lost:", 0) == 0;
    }
    if (!f.flags.empty()) flagged_any.push_back(f.frame);
    for (std::size_t l = 0; l < kNumLandmarks; ++l) {
      if (!reasons[l].empty()) flagged[l].push_back({f.frame, reasons[l], lost_only[l]});
    }
  }
  for (auto& v : flagged) {
    std::stable_sort(v.begin(), v.end(), [](const Flagged& a, const Flagged& b) { return !a.lost_only && b.lost_only; });
  }
  for (Landmark l : kAllLandmarks) {
    if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
    const LandmarkSummary& s = rep.track.summary[LandmarkIndex(l)];
    h << "<tr><td>" << LandmarkName(l) << "</td><td>" << Fmt(100 * s.tracked_fraction, 1) << "</td><td>"
      << Fmt(100 * s.filled_fraction, 1) << "</td><td>" << Fmt(100 * s.lost_fraction, 1) << "</td><td>"
      << Fmt(s.mean_confidence, 2) << "</td><td>" << flagged[LandmarkIndex(l)].size() << "</td></tr>";
  }
  h << "</table>\n";
  {
    json ds = json::array();
    std::vector<std::string> labels;
    std::vector<double> tr, fi, lo;
    for (Landmark l : kAllLandmarks) {
      if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
      const LandmarkSummary& s = rep.track.summary[LandmarkIndex(l)];
      labels.emplace_back(LandmarkName(l));
      tr.push_back(100 * s.tracked_fraction);
      fi.push_back(100 * s.filled_fraction);
      lo.push_back(100 * s.lost_fraction);
    }
    ds.push_back({{"label", "tracked"}, {"values", tr}, {"color", "#2ca02c"}});
    ds.push_back({{"label", "filled"}, {"values", fi}, {"color", "#e6b800"}});
    ds.push_back({{"label", "lost"}, {"values", lo}, {"color", "#d62728"}});
    page.Chart("marker-frames by status", "landmark", "% of frames", ds, "bar", 560, 300, {{"labels", labels}});
    json cs = json::array();
    std::vector<double> t;
    for (const TrackedFrame& f : rep.track.frames) t.push_back(f.time_s);
    for (Landmark l : kAllLandmarks) {
      if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
      std::vector<double> c;
      for (const TrackedFrame& f : rep.track.frames) {
        const TrackedPoint& p = f.points[LandmarkIndex(l)];
        c.push_back(p.status == MarkerStatus::kLost ? kNaN : p.confidence);
      }
      cs.push_back(Line(std::string(LandmarkName(l)), t, c, kColours[LandmarkIndex(l)], 1.2));
    }
    page.Chart("tracking confidence (gaps: lost)", "time (s)", "confidence (0..1)", cs);
  }
  const fs::path overlays = out / "track" / "overlays";
  const auto images = OverlayImages(overlays);
  if (fs::exists(overlays / "overlay.mp4")) {
    h << "<p>Overlay video of every frame: <a href=\"track/overlays/overlay.mp4\">track/overlays/overlay.mp4</a></p>";
  }
  for (const fs::path& p : FilesIn(overlays, {".png"})) {
    h << "<p>Contact sheet of the flagged frames: <a href=\"" << Rel(out, p) << "\">" << Esc(p.filename().string())
      << "</a></p>";
  }
  bool any_thumb = false;
  for (Landmark l : kAllLandmarks) {
    if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
    const auto& fr = flagged[LandmarkIndex(l)];
    if (fr.empty()) continue;
    h << "<h3>Flagged frames: " << LandmarkName(l) << " (" << fr.size() << ")</h3><div class=\"thumbs\">";
    int shown = 0;
    for (const Flagged& f : fr) {
      const auto it = images.find(f.frame);
      if (it == images.end()) continue;
      const std::string r = Rel(out, it->second);
      h << "<a href=\"" << r << "\"><img src=\"" << r << "\" alt=\"frame " << f.frame << "\" title=\"frame "
        << f.frame << ": " << Esc(f.reasons) << "\"></a>";
      any_thumb = true;
      if (++shown == 12) break;
    }
    if (shown < static_cast<int>(fr.size())) h << "<span class=\"note\"> … " << fr.size() - shown << " more in the overlays folder</span>";
    h << "</div>";
  }
  if (!flagged_any.empty() && !any_thumb) {
    h << "<p class=\"note\">" << flagged_any.size() << " frames are flagged; no overlay images were written "
      << "(run without --no-overlays to see them).</p>";
  }
  h << "</section>\n";

  // Calibration.
  const fs::path calib_json = out / "calibration" / "calib.json";
  h << "<section id=\"calibration\"><h2>Calibration</h2>";
  if (fs::exists(calib_json)) {
    const json s = ReadJsonFile(calib_json);
    h << "<p>Reprojection error " << Fmt(s.value("rms_px", kNaN), 3) << " px RMS";
    if (s.contains("views_used")) h << " from " << s["views_used"] << " of " << s["views_total"] << " views";
    if (s.contains("plane") && s["plane"].is_object() && s["plane"].contains("residual_rms_mm"))
      h << "; walking-plane residual " << Fmt(s["plane"]["residual_rms_mm"].get<double>(), 2) << " mm RMS";
    h << ". Details: <a href=\"calibration/calib.json\">calib.json</a>, <a href=\"calibration/calib.yml\">calib.yml</a>.</p>";
    if (s.contains("views") && s["views"].is_array()) {
      std::vector<std::string> labels;
      std::vector<double> err;
      for (const json& v : s["views"]) {
        labels.push_back(v.value("name", "?") + " (" + v.value("status", "?") + ")");
        err.push_back(v["rms_px"].is_number() ? v["rms_px"].get<double>() : kNaN);
      }
      json ds = json::array({{{"label", "reprojection RMS (px)"}, {"values", err}, {"color", "#1f77b4"}}});
      page.Chart("reprojection error per calibration view", "view", "px", ds, "bar", 560, 300, {{"labels", labels}});
    }
    h << "<div class=\"thumbs\">";
    for (const fs::path& p : FilesIn(out / "calibration" / "calib_check", {".png", ".jpg"})) {
      const std::string r = Rel(out, p);
      h << "<a href=\"" << r << "\"><img src=\"" << r << "\" alt=\"" << Esc(p.filename().string()) << "\" title=\""
        << Esc(p.filename().string()) << "\"></a>";
    }
    h << "</div>";
  } else {
    h << "<p>Calibration from a file given to the run (no check images here).</p>";
  }
  h << "</section>\n";

  // Filtering: residual analysis.
  h << "<section id=\"filtering\"><h2>Filtering: residual analysis</h2><p>Each coordinate's residual between raw "
       "and filtered data against the cut-off, the straight line fitted to its noise tail, and the cut-off used "
       "(Winter's method; clamped to the allowed range when marked).</p>";
  if (!kin.cutoff_rule_note.empty()) h << "<p>Cut-offs: " << Esc(kin.cutoff_rule_note) << ".</p>";
  h << "<div class=\"grid\">";
  for (const CoordinateFilterInfo& f : kin.filters) {
    if (f.residual.cutoff_hz.empty()) continue;
    json ds = json::array();
    std::vector<double> res_mm, tail_mm;
    for (double r : f.residual.residual) res_mm.push_back(1000 * r);
    for (double r : f.residual.tail_fit) tail_mm.push_back(1000 * r);
    ds.push_back(Line("residual", f.residual.cutoff_hz, res_mm, "#1f77b4", 2));
    if (!tail_mm.empty()) ds.push_back(Line("noise line", f.residual.cutoff_hz, tail_mm, "#7f7f7f", 1, true));
    double top = 0;
    for (double r : res_mm) top = std::max(top, std::isfinite(r) ? r : 0.0);
    ds.push_back(Line("cut-off used " + Fmt(f.cutoff_hz, 1) + " Hz" + (f.clamped ? " (clamped)" : ""),
                      {f.cutoff_hz, f.cutoff_hz}, {0.0, top}, "#d62728", 2));
    page.Chart(f.column, "cut-off (Hz)", "residual (mm)", ds, "line", 360, 220);
  }
  h << "</div></section>\n";

  // Segments.
  h << "<section id=\"segments\"><h2>Segments</h2><p>Consistent (rigid-body) fit: "
    << (kin.consistent_fitted ? "applied" : "not applied") << " — " << Esc(kin.consistent_fit_note);
  if (kin.fit_ran) h << "; marker residual " << Fmt(1000 * kin.fit_residual_rms_m, 1) << " mm RMS";
  h << ".</p><table><tr><th>segment</th><th>length (m)</th><th>mass (kg)</th><th>CM from proximal (m)</th>"
       "<th>inertia (kg m²)</th><th>source</th></tr>";
  for (const auto& [name, s] : kin.model) {
    h << "<tr><td>" << Esc(name) << "</td><td>" << Fmt(s.length_m, 4) << "</td><td>" << Fmt(s.mass_kg, 3)
      << "</td><td>" << Fmt(s.com_from_proximal_m, 4) << "</td><td>" << Fmt(s.inertia_kgm2, 5) << "</td><td>"
      << Esc(s.source) << "</td></tr>";
  }
  h << "</table>";
  if (!kin.fitted_lengths_m.empty()) {
    h << "<p>Fitted constants:";
    for (const auto& [k, v] : kin.fitted_lengths_m) h << " " << Esc(k) << " " << Fmt(v, 4) << ";";
    h << "</p>";
  }
  h << "</section>\n";

  // Gait events and temporal-spatial parameters.
  h << "<section id=\"gait\"><h2>Gait events and temporal-spatial parameters</h2><table>"
    << "<tr><th>cycles</th><td>" << gait.cycles << "</td></tr>"
    << "<tr><th>stride time</th><td>" << Fmt(gait.stride_time_s, 3) << " s</td></tr>"
    << "<tr><th>cadence</th><td>" << Fmt(gait.cadence_steps_per_min, 1) << " steps/min</td></tr>"
    << "<tr><th>walking speed</th><td>" << Fmt(gait.speed_mps, 2) << " m/s</td></tr>"
    << "<tr><th>stride length</th><td>" << Fmt(gait.stride_length_m, 3) << " m</td></tr>"
    << "<tr><th>step length</th><td>" << Fmt(gait.step_length_m, 3) << " m</td></tr>"
    << "<tr><th>stance</th><td>" << Fmt(gait.stance_percent, 1) << " % of the stride</td></tr></table>";
  for (const std::string& n : gait.notes) h << "<p class=\"note\">" << Esc(n) << "</p>";
  h << "<table><tr><th>event</th><th>side</th><th>from</th><th>time (s)</th><th>frame</th></tr>";
  for (const GaitEvent& e : kin.events) {
    h << "<tr><td>" << Esc(e.type) << "</td><td>" << Esc(e.side) << "</td><td>" << Esc(e.source) << "</td><td>"
      << Fmt(e.time_s, 3) << "</td><td>" << e.frame << "</td></tr>";
  }
  h << "</table></section>\n";

  // Joint angles over the gait cycle.
  struct JointRef {
    const char* key;
    const char* title;
    const char* winter_angle;
    const char* schwartz_angle;
    int dyn;  // index in dynamics joints
    const char* winter_moment;
    const char* schwartz_moment;
    double clinical_sign;  // clinical = sign * Winter
    const char* winter_power;
    const char* schwartz_power;
  };
  const JointRef joints[] = {
      {"hip_flexion", "hip", "hip_theta_deg", "Hip Flex/Extension", 2, "thigh_hip_moment_Nm", "Hip Ext/Flexion", -1,
       "hip_muscle_power_W", "Hip"},
      {"knee_flexion", "knee", "knee_theta_deg", "Knee Flex/Extension", 1, "leg_knee_moment_Nm", "Knee Ext/Flexion",
       1, "knee_muscle_power_W", "Knee"},
      {"ankle_dorsiflexion", "ankle", "ankle_theta_deg", "Ankle Dorsi/Plantarflexion", 0, "foot_ankle_moment_Nm",
       "Ankle Dorsi/Plantarflexion", -1, "ankle_muscle_power_W", "Ankle"}};
  const std::string wlabel = "Winter 2009 App. A (one adult stride)";
  const std::string nlabel = "children, free speed, mean ± 1 SD (Schwartz 2008)";
  h << "<section id=\"angles\"><h2>Joint angles over the gait cycle</h2><p>0–100 % from a near-foot heel strike "
       "to the next; thin lines: each cycle; dashed: Winter's Appendix A stride; grey band: normative children's "
       "data (a plausibility band; their hip angle is relative to the pelvis, ours to the trunk).</p><div class=\"grid\">";
  for (const JointRef& j : joints) {
    const auto it = kin.joint_angles_rad.find(j.key);
    if (it == kin.joint_angles_rad.end()) continue;
    std::vector<double> deg(it->second.size());
    for (std::size_t i = 0; i < deg.size(); ++i) deg[i] = it->second[i] * 180.0 / M_PI;
    const auto wc = WinterCurve(winter / "winter_A4_joint_angular_kinematics.flat.csv", j.winter_angle, 1.0, wlabel);
    const auto nc = SchwartzCurve(norms / "schwartz2008_joint_angles_deg.csv", j.schwartz_angle, 1.0, nlabel);
    if (!wc || !nc) ref_notes.push_back(Cat("reference curves for the ", j.title, " angle not found in ", options.reference_dir.string()));
    CycleChart(page, std::string(j.key) + " (deg)", "deg", Cycles(kin, kin.time_s, deg), wc, nc);
  }
  h << "</div></section>\n";

  if (rep.dynamics) {
    const dynamics::DynamicsResult& d = *rep.dynamics;
    const bool clinical = options.convention == dynamics::MomentConvention::kClinical;
    const std::vector<bool> kinetic = KineticCycles(kin, d);
    h << "<section id=\"moments\"><h2>Joint moments over the gait cycle</h2>";
    int left_out = 0;
    for (bool b : kinetic) left_out += !b;
    if (left_out > 0) {
      h << "<p class=\"note\">" << left_out << " of " << kinetic.size() << " cycles had their stance off the force "
        << "plate: left out of the moment and power plots (their loads lack the ground force).</p>";
    }
    h << "<div class=\"grid\">";
    for (const JointRef& j : joints) {
      const dynamics::JointSeries& js = d.joints[static_cast<std::size_t>(j.dyn)];
      if (!js.computed) continue;
      const double s = clinical ? j.clinical_sign : 1.0;
      std::vector<double> m(js.moment_Nm.size());
      for (std::size_t i = 0; i < m.size(); ++i) m[i] = s * js.moment_Nm[i];
      // Winter's table is in Winter's convention; Schwartz's in the clinical one (per kg).
      const auto wc = WinterCurve(winter / "winter_A5_reaction_forces_moments_grf.flat.csv", j.winter_moment, s, wlabel);
      const double to_display = clinical ? 1.0 : j.clinical_sign;  // clinical -> Winter: same sign factor
      const auto nc = SchwartzCurve(norms / "schwartz2008_joint_moments_Nm_per_kg.csv", j.schwartz_moment,
                                    to_display * d.body_mass_kg, nlabel + " × body mass");
      CycleChart(page, std::string(j.title) + " moment (N m, " + dynamics::MomentConventionName(options.convention) + ")",
                 "N m", Cycles(kin, d.time_s, m, &kinetic), wc, nc);
    }
    h << "</div></section>\n<section id=\"powers\"><h2>Joint powers over the gait cycle</h2><p>Positive: "
         "generation, negative: absorption.</p><div class=\"grid\">";
    for (const JointRef& j : joints) {
      const dynamics::JointSeries& js = d.joints[static_cast<std::size_t>(j.dyn)];
      if (!js.computed) continue;
      const auto wc = WinterCurve(winter / "winter_A7_joint_powers_transfer.flat.csv", j.winter_power, 1.0, wlabel);
      const auto nc = SchwartzCurve(norms / "schwartz2008_joint_powers_W_per_kg.csv", j.schwartz_power,
                                    d.body_mass_kg, nlabel + " × body mass");
      CycleChart(page, std::string(j.title) + " power (W)", "W", Cycles(kin, d.time_s, js.power_W, &kinetic), wc, nc);
    }
    h << "</div></section>\n<section id=\"grf\"><h2>Ground reaction force</h2><p>On the near foot, walking frame "
         "(x forward, y up), as used by the inverse dynamics (filtered, on the video's clock).</p>";
    std::vector<double> fx, fy, cop;
    for (const dynamics::GroundLoad& g : d.ground) {
      fx.push_back(g.force.x());
      fy.push_back(g.force.y());
      cop.push_back(g.contact ? g.cop.x() : kNaN);
    }
    json ds = json::array({Line("fx (N)", d.time_s, fx, "#1f77b4", 1.8), Line("fy (N)", d.time_s, fy, "#d62728", 1.8)});
    page.Chart("ground reaction force", "time (s)", "N", ds, "line", 760, 320);
    page.Chart("centre of pressure (walking frame x)", "time (s)", "m",
               json::array({Line("COP x (m)", d.time_s, cop, "#2ca02c", 1.8)}));
    h << "<p>Newton–Euler and the multibody (Lagrange-multiplier) formulation differ by at most "
      << Fmt(d.ne_mb_max_force_diff_N, 6) << " N and " << Fmt(d.ne_mb_max_moment_diff_Nm, 6) << " N m.</p></section>\n";
  }

  if (rep.truth) {
    const TruthComparison& t = *rep.truth;
    h << "<section id=\"truth\"><h2>Against the synthetic truth</h2><p>Tracked markers " << Fmt(t.landmark_rms_px, 3)
      << " px RMS (max " << Fmt(t.landmark_max_px, 2) << " px); hidden but reported tracked: " << t.tracked_hidden
      << ". Joint angles RMS vs the " << Esc(t.angle_truth) << " truth: hip " << Fmt(t.hip_rms_deg) << "°, knee "
      << Fmt(t.knee_rms_deg) << "°, ankle " << Fmt(t.ankle_rms_deg) << "°.</p></section>\n";
  }
  if (!ref_notes.empty()) {
    h << "<section><h2>Reference data</h2>";
    for (const std::string& n : ref_notes) h << "<p class=\"note\">" << Esc(n) << "</p>";
    h << "</section>\n";
  }

  const std::string doc = html::Document("sagitta report: " + rep.track.video.filename().string(), h.str(),
                                         page.charts, options);
  const fs::path path = out / "report.html";
  AtomicWriteFile(path, doc);
  return path;
}

namespace html {

json Line(const std::string& label, const std::vector<double>& x, const std::vector<double>& y,
          const std::string& colour, double width, bool dashed) {
  return sagitta::Line(label, x, y, colour, width, dashed);
}
void Band(json& datasets, const std::string& label, const std::vector<double>& x, const std::vector<double>& lo,
          const std::vector<double>& hi, const std::string& fill) {
  sagitta::Band(datasets, label, x, lo, hi, fill);
}
std::string Escape(const std::string& s) { return Esc(s); }

std::string Canvas(json& charts, json spec, int width, int height) {
  const std::string id = "chart" + std::to_string(charts.size());
  spec["id"] = id;
  charts.push_back(std::move(spec));
  return Cat("<div class=\"plot\"><canvas id=\"", id, "\" width=\"", width, "\" height=\"", height,
             "\"></canvas></div>\n");
}

std::string Document(const std::string& title, const std::string& body, const json& charts,
                     const HtmlReportOptions& options) {
  std::string data = json({{"charts", charts}}).dump();
  // Inside <script>: no "</" may close the element early.
  for (std::size_t p = 0; (p = data.find("</", p)) != std::string::npos; p += 3) data.replace(p, 2, "<\\/");
  options.Check();
  std::string lib = ReadTextFile(options.chart_js);
  for (std::size_t p = 0; (p = lib.find("</script", p)) != std::string::npos; p += 9) lib.replace(p, 8, "<\\/script");

  std::ostringstream doc;
  doc << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
      << Escape(title) << "</title>\n"
      << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; "
         "style-src 'unsafe-inline'; img-src 'self' file: data:; media-src 'self' file:\">\n"
      << "<style>body{font-family:sans-serif;margin:1.5em;max-width:1250px;color:#222}"
         "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}"
         ".grid{display:flex;flex-wrap:wrap;gap:8px}.plot{display:inline-block;margin:4px}"
         ".thumbs img{height:90px;margin:2px;border:1px solid #999}.warn li{color:#a30}.note{color:#666}"
         "section{margin-bottom:1.5em}</style>\n</head><body>\n"
      << body << "\n<p class=\"note\">Plots: Chart.js " << "(Debian libjs-chart.js, inlined); hover a curve for values, "
      << "click a legend entry to hide or show it.</p>\n"
      << "<script>\n" << lib << "\n</script>\n<script>\nconst SAGITTA = " << data << ";\n" << R"JS(
(function () {
  for (const c of SAGITTA.charts) {
    const el = document.getElementById(c.id);
    let cfg;
    if (c.type === 'bar') {
      cfg = {type: 'bar', data: {labels: c.labels, datasets: c.datasets.map(d => ({label: d.label, data: d.values,
              backgroundColor: d.color}))},
             options: {animation: false, responsive: false,
                       scales: {x: {title: {display: true, text: c.x}}, y: {title: {display: true, text: c.y}}},
                       plugins: {title: {display: true, text: c.title}}}};
    } else {
      cfg = {type: 'line', data: {datasets: c.datasets.map(d => ({label: d.label, data: d.data,
              borderColor: d.color, backgroundColor: d.bg || d.color, borderWidth: d.width,
              borderDash: d.dash || [], pointRadius: 0, pointHitRadius: 4, fill: d.fill || false,
              spanGaps: false, tension: 0}))},
             options: {animation: false, responsive: false, parsing: true,
                       interaction: {mode: 'nearest', intersect: false},
                       scales: {x: {type: 'linear', title: {display: true, text: c.x}},
                                y: {title: {display: true, text: c.y}}},
                       plugins: {title: {display: true, text: c.title},
                                 legend: {labels: {boxWidth: 12, filter: item => !item.text.startsWith('_')}},
                                 tooltip: {filter: item => !item.dataset.label.startsWith('_')}}}};
    }
    new Chart(el, cfg);
  }
})();
)JS" << "</script>\n</body></html>\n";
  return doc.str();
}

}  // namespace html

}  // namespace sagitta
