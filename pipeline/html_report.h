// report.html: one self-contained page per run (opens offline: no network, no CDN). Plots are
// drawn in the browser by Chart.js, read at run time from Debian's libjs-chart.js and inlined into
// the page (hover shows values, a legend click toggles a series); images and files of the run are
// linked by relative paths inside the run directory. Also the figures the page shows that are
// computed here: temporal-spatial gait parameters, cycle-normalised curves, plain-word warnings.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynamics/dynamics.h"
#include "kinematics/kinematics.h"

namespace sagitta {

struct PipelineReport;

#ifndef SAGITTA_REFERENCE_DIR
#define SAGITTA_REFERENCE_DIR ""
#endif

struct HtmlReportOptions {
  // Chart.js (UMD build) from Debian's libjs-chart.js; a missing file is an InputError naming it
  // and the package (checked before the run starts).
  std::filesystem::path chart_js = "/usr/share/javascript/chart.js/chart.min.js";
  // Folder with winter/ (Winter 2009, Appendix A tables) and norms/ (Schwartz 2008) reference
  // curves; the source tree's testdata/ by default. Missing files: the bands are left out and the
  // report says so.
  std::filesystem::path reference_dir = SAGITTA_REFERENCE_DIR;
  // Moment sign convention of the plotted moments (the run's --convention).
  dynamics::MomentConvention convention = dynamics::MomentConvention::kWinter;

  void Check() const;
};

// Temporal-spatial parameters from the kinematics' gait events and cycles (near heel strike to
// next near heel strike), walking frame. NaN where not computable (note says why).
struct GaitParameters {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int cycles = 0;
  double stride_time_s = kNaN;         // mean over cycles
  double cadence_steps_per_min = kNaN; // 2 steps per stride: 120 / stride time
  double stride_length_m = kNaN;       // heel x at the next near heel strike minus at this one
  double speed_mps = kNaN;             // stride length / stride time; else trochanter mean speed
  double step_length_m = kNaN;         // near heel to far heel at far heel strike (far leg only)
  double stance_percent = kNaN;        // near toe-off within the cycle, % of the stride
  std::vector<std::string> notes;
};
GaitParameters ComputeGaitParameters(const KinematicsResult& kin);

// `values` sampled at `time_s`, linearly interpolated at `points` evenly spaced instants from
// start_s to end_s (0..100 %); NaN where the neighbours are missing or outside the samples.
std::vector<double> NormaliseToCycle(const std::vector<double>& time_s, const std::vector<double>& values,
                                     double start_s, double end_s, int points = 101);

// Plain-word warnings: tracker verdict `review` or `failed` with its first reasons, the tracker's
// warnings (TrackWarnings: the shoulder tracked without, a camera that moved), markers lost or filled during a stance, large
// consistent-fit residual, clamped cut-offs, forces not covering the clip, no full gait cycle,
// segments not computed.
std::vector<std::string> ReportWarnings(const PipelineReport& rep, const dynamics::ForceRecord* forces,
                                        const dynamics::ForceOptions& force_options);

// Key figures of a run for batch pages (trial_summary.json): verdict, frames, rate, cycles, gait
// parameters, warnings, peak moments, and the mean over the trial's cycles (101 points, 0..100 %)
// of each joint angle (deg, "<joint>_angle_deg"), moment (N m in `convention`, "<joint>_moment_Nm")
// and power (W, "<joint>_power_W"), null where not computed.
nlohmann::json TrialSummary(const PipelineReport& rep, dynamics::MomentConvention convention);

// Writes out/report.html (atomically) and returns its path.
std::filesystem::path WriteHtmlReport(const std::filesystem::path& out, const PipelineReport& rep,
                                      const HtmlReportOptions& options);

}  // namespace sagitta

namespace sagitta::html {

// Page helpers shared by report.html and the batch pages: a chart spec is {"id", "title", "x",
// "y", "type": "line" | "bar", "datasets": [...]}; the page's script draws it into <canvas id>.
nlohmann::json Line(const std::string& label, const std::vector<double>& x, const std::vector<double>& y,
                    const std::string& colour, double width = 1.5, bool dashed = false);
// Two datasets: the upper filled down to the lower; labels starting with '_' stay out of the legend.
void Band(nlohmann::json& datasets, const std::string& label, const std::vector<double>& x,
          const std::vector<double>& lo, const std::vector<double>& hi, const std::string& fill);
std::string Escape(const std::string& s);
// <canvas> markup for chart `id` (the spec goes into `charts`).
std::string Canvas(nlohmann::json& charts, nlohmann::json spec, int width = 560, int height = 300);
// The whole document: `body` HTML, Chart.js inlined from options.chart_js, the charts' script.
std::string Document(const std::string& title, const std::string& body, const nlohmann::json& charts,
                     const HtmlReportOptions& options);

}  // namespace sagitta::html
