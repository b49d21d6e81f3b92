#include "pipeline/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/csv.h"
#include "core/io.h"
#include "core/output_dir.h"
#include "pipeline/pipeline.h"
#include "pipeline/plot.h"

namespace sagitta {
namespace fs = std::filesystem;

namespace {

std::string Fmt(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::vector<double> Degrees(const std::vector<double>& rad) {
  std::vector<double> d(rad.size());
  for (std::size_t i = 0; i < rad.size(); ++i) d[i] = rad[i] * 180.0 / M_PI;
  return d;
}

const cv::Scalar kBlue(200, 80, 20), kGrey(140, 140, 140), kRed(40, 40, 200);

}  // namespace

fs::path WriteReport(const fs::path& out, const PipelineReport& rep) {
  const fs::path plots = out / "plots";
  EnsureDirectory(plots);
  const KinematicsResult& kin = rep.kinematics;

  // Joint angles over time, with the synthetic truth when known.
  std::optional<TimeSeries> truth_angles;
  if (rep.truth) {
    CsvReadOptions framed;
    framed.require_frame = true;
    // The bone truth when the dataset has it (the rigid skeleton the markers ride on).
    const fs::path bone = rep.truth->truth_dir / "truth_bone_angles.csv";
    truth_angles = ReadTimeSeriesCsv(fs::exists(bone) ? bone : rep.truth->truth_dir / "truth_angles.csv", framed);
  }
  const std::pair<const char*, const char*> joints[] = {
      {"hip_flexion", "hip flexion (deg)"},
      {"knee_flexion", "knee flexion (deg)"},
      {"ankle_dorsiflexion", "ankle dorsiflexion (deg)"}};
  std::vector<std::string> plot_files;
  for (const auto& [key, label] : joints) {
    const auto it = kin.joint_angles_rad.find(key);
    if (it == kin.joint_angles_rad.end()) continue;
    std::vector<PlotSeries> s{{"sagitta", kin.time_s, Degrees(it->second), kBlue, 2}};
    const std::string col = std::string(key) + "_deg";
    if (truth_angles && truth_angles->Has(col)) {
      s.push_back({"truth", truth_angles->time_s(), truth_angles->Column(col), kGrey, 1});
    }
    PlotOptions o;
    o.title = label;
    o.x_label = "time (s)";
    o.y_label = "deg";
    const std::string file = std::string(key) + ".png";
    WriteLinePlot(plots / file, s, o);
    plot_files.push_back(file);
  }
  if (rep.dynamics) {
    for (const dynamics::JointSeries& j : rep.dynamics->joints) {
      if (!j.computed) continue;
      PlotOptions o;
      o.title = j.name + " moment of force (Winter: on the distal segment, CCW +)";
      o.x_label = "time (s)";
      o.y_label = "N m";
      const std::string file = j.name + "_moment.png";
      WriteLinePlot(plots / file, {{"moment", rep.dynamics->time_s, j.moment_Nm, kRed, 2}}, o);
      plot_files.push_back(file);
    }
  }

  std::ostringstream md;
  md << "# sagitta run report\n\nThe full report with interactive plots: [report.html](report.html). "
        "Inputs, options and their hashes: [run.json](run.json).\n\n";
  // The same plain-word warnings as report.html and run.json, first.
  if (!rep.warnings.empty()) {
    md << "## Warnings\n\n";
    for (const std::string& w : rep.warnings) md << "- " << w << "\n";
    md << "\n";
  }
  md << "## Tracking\n\n";
  md << "- video: `" << PathRelativeTo(rep.track.video, rep.out).string() << "`, " << rep.track.frames.size() << " frames at "
     << Fmt(rep.track.rate_hz, 2) << " Hz, walking " << (rep.track.right_to_left ? "right to left" : "left to right")
     << "\n- tracker verdict: " << TrackVerdictName(rep.track.verdict) << " (reasons in `track/track.json`)"
     << "\n\n| landmark | tracked % | filled % | lost % | mean confidence |\n|---|---|---|---|---|\n";
  for (Landmark l : kAllLandmarks) {
    if (!rep.track.landmarks[LandmarkIndex(l)]) continue;  // not in the tracked set (--landmarks)
    const LandmarkSummary& s = rep.track.summary[LandmarkIndex(l)];
    md << "| " << LandmarkName(l) << " | " << Fmt(100 * s.tracked_fraction, 1) << " | "
       << Fmt(100 * s.filled_fraction, 1) << " | " << Fmt(100 * s.lost_fraction, 1) << " | "
       << Fmt(s.mean_confidence, 2) << " |\n";
  }
  md << "\nOverlays to re-check every frame: `track/overlays/`.\n\n## Kinematics\n\n";
  md << "- consistent fit: " << (kin.consistent_fitted ? "yes" : "no") << " (" << kin.consistent_fit_note << ")";
  if (kin.consistent_fitted) md << ", marker residual RMS " << Fmt(1000 * kin.fit_residual_rms_m, 1) << " mm";
  md << "\n\n| segment | length (m) | mass (kg) | CM from proximal (m) | inertia (kg m²) |\n|---|---|---|---|---|\n";
  for (const auto& [name, s] : kin.model) {
    md << "| " << name << " | " << Fmt(s.length_m, 4) << " | " << Fmt(s.mass_kg, 3) << " | "
       << Fmt(s.com_from_proximal_m, 4) << " | " << Fmt(s.inertia_kgm2, 5) << " |\n";
  }
  for (const MissingSegment& m : kin.missing) md << "\n- not computed: " << m.name << " (" << m.reason << ")";
  md << "\n\nGait events: " << kin.events.size() << "; cycles: " << kin.cycles.size() << ".\n\n";
  if (rep.dynamics) {
    const dynamics::DynamicsResult& d = *rep.dynamics;
    md << "## Dynamics\n\n- Newton–Euler vs multibody (Lagrange multipliers): max difference "
       << Fmt(d.ne_mb_max_force_diff_N, 6) << " N, " << Fmt(d.ne_mb_max_moment_diff_Nm, 6) << " N m\n";
    if (d.forward_run) {
      md << "- forward dynamics over the stance, max joint-angle drift (deg):";
      for (double e : d.forward.max_abs_error_deg) md << " " << Fmt(e, 2);
      md << "\n";
    } else {
      md << "- forward dynamics: " << d.forward_note << "\n";
    }
    md << "\n| joint | peak |moment| (N m) | stance work +/− (J) |\n|---|---|---|\n";
    for (std::size_t j = 0; j < d.joints.size(); ++j) {
      double peak = 0;
      for (double m : d.joints[j].moment_Nm) {
        if (std::isfinite(m)) peak = std::max(peak, std::fabs(m));
      }
      md << "| " << d.joints[j].name << " | " << Fmt(peak, 1) << " | " << Fmt(d.stance_work[j].positive_J, 2)
         << " / " << Fmt(d.stance_work[j].negative_J, 2) << " |\n";
    }
    md << "\n";
  }
  if (rep.truth) {
    const TruthComparison& t = *rep.truth;
    md << "## Against the synthetic truth\n\n- tracked markers: RMS " << Fmt(t.landmark_rms_px, 3)
       << " px, max " << Fmt(t.landmark_max_px, 2) << " px; hidden but reported tracked: "
       << t.tracked_hidden << "\n- joint angles RMS error vs the " << t.angle_truth << " truth: hip "
       << Fmt(t.hip_rms_deg) << "°, knee " << Fmt(t.knee_rms_deg) << "°, ankle " << Fmt(t.ankle_rms_deg)
       << "° (vs the skin-marker lines: " << Fmt(t.hip_marker_rms_deg) << "°, " << Fmt(t.knee_marker_rms_deg)
       << "°, " << Fmt(t.ankle_marker_rms_deg) << "°)\n- segment lengths minus the truth's median marker distance (mm):";
    for (const auto& [name, e] : t.length_error_m) md << " " << name << " " << Fmt(1000 * e, 1);
    if (!t.bone_length_error_m.empty()) {
      md << "\n- segment lengths minus the bone length (mm):";
      for (const auto& [name, e] : t.bone_length_error_m) md << " " << name << " " << Fmt(1000 * e, 1);
    }
    md << "\n\n";
  }
  if (!rep.notes.empty()) {
    md << "## Notes\n\n";
    for (const std::string& n : rep.notes) md << "- " << n << "\n";
    md << "\n";
  }
  md << "## Plots\n\n";
  for (const std::string& f : plot_files) md << "![" << f << "](plots/" << f << ")\n";
  const fs::path path = out / "report.md";
  AtomicWriteFile(path, md.str());
  return path;
}

}  // namespace sagitta
