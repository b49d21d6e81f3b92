// `sagitta run`: the whole chain in one call — calibration (from a file or from checkerboard
// views), tracking, kinematics, dynamics — plus a report (report.md, plots) and run.json with the
// resolved options, so every result says how it was made. The top library layer, above dynamics.
//
// Output layout under options.out:
//   calibration/calib.yml (+ .json, _check/)   only when calibrated here
//   track/landmarks_px.csv, track/track.json, track/overlays/
//   kinematics/ (landmarks_m.csv, segments.csv, angles.csv, kinematics.json, ...)
//   dynamics/   (joint_loads.csv, dynamics.json, ...)   only with forces
//   export/markers.trc, export/grf.mot, export/external_loads.xml, export/angles.mot (OpenSim)
//   plots/*.png, report.md, report.html (self-contained), run.json (written last: its presence
//   means the run completed; it holds the resolved options and the inputs' SHA-256 hashes)
//
// The stages are the stage commands' library calls, in the same order and reading the same
// files (landmarks_px.csv, the kinematics directory), so `sagitta run` writes byte-identical files
// to `sagitta calibrate`, `track`, `kinematics`, `dynamics` run one by one with the same options.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibrate.h"
#include "dynamics/dynamics.h"
#include "kinematics/kinematics.h"
#include "pipeline/html_report.h"
#include "core/progress.h"
#include "synth/synth.h"
#include "tracker/tracker.h"

namespace sagitta {

struct PipelineOptions {
  std::filesystem::path video;       // required
  // Either an existing calibration file, or views + plane image to calibrate here.
  std::filesystem::path calib_file;
  std::optional<CalibrateOptions> calibrate;  // its `out` is set to out/calibration/calib.yml
  std::filesystem::path subject;     // subject.yml (required)
  std::filesystem::path forces;      // forces.csv (optional: no dynamics without it)
  std::filesystem::path out;         // output directory (required)
  TrackOptions track;
  bool overlays = true;              // re-check images and overlay video of the tracking
  OverlayOptions overlay;
  KinematicsOptions kinematics;
  dynamics::DynamicsOptions dynamics;
  // Ground truth of a synthetic clip (a `sagitta synth` directory): when set, the report also
  // compares the tracked landmarks and the joint angles with the truth.
  std::filesystem::path truth_dir;
  // report.html: where Chart.js and the reference curves are read from (html_report.h).
  HtmlReportOptions html;
  bool exports = true;                // export/ (OpenSim files)
  ProgressCallback progress;          // stage by stage; empty = silent

  void Check() const;
};

// Agreement of the pipeline's output with a synthetic clip's truth (docs/synth.md: a rigid
// skeleton, truth_bone_*.csv, whose skin markers, truth_px / truth_m / truth_angles.csv, carry a
// few mm of soft-tissue artefact).
struct TruthComparison {
  std::filesystem::path truth_dir;  // the synth dataset compared with (truth_*.csv)
  double landmark_rms_px = 0.0;   // visible, tracked marker-frames vs truth_px (skin markers)
  double landmark_max_px = 0.0;
  long long tracked_hidden = 0;   // marker-frames reported tracked while hidden (must be 0)
  // Joint angles (RMS, deg) vs the bone truth (truth_bone_angles.csv), or vs the marker-line truth
  // when the directory has no bone truth (angle_truth says which: "bone" | "markers").
  std::string angle_truth;
  double hip_rms_deg = 0.0, knee_rms_deg = 0.0, ankle_rms_deg = 0.0;
  // The same vs the skin-marker-line truth (truth_angles.csv).
  double hip_marker_rms_deg = 0.0, knee_marker_rms_deg = 0.0, ankle_marker_rms_deg = 0.0;
  // Per segment model length: minus the truth's median marker distance (truth_m.csv), and minus
  // the bone length (truth_bone_m.csv; empty without it), metres.
  std::vector<std::pair<std::string, double>> length_error_m;
  std::vector<std::pair<std::string, double>> bone_length_error_m;
};

struct PipelineReport {
  std::filesystem::path out, report_md, report_html, run_json;
  nlohmann::json run;          // what run.json holds
  CameraModel camera;
  TrackResult track;
  KinematicsResult kinematics;
  std::optional<dynamics::DynamicsResult> dynamics;
  std::optional<TruthComparison> truth;
  std::vector<std::string> notes;  // what was skipped and why
  std::vector<std::string> warnings;  // plain-word warnings (also in report.html and run.json)
};

// The inputs' content hashes as run.json records them: {"video": {"path", "sha256"}, ...};
// calibration views as "calibration_images": [{"path", "sha256"}...] in name order. InputError
// naming a missing file.
nlohmann::json InputHashes(const PipelineOptions& options);

// The resolved options as run.json records them (every field a `run` flag can set).
nlohmann::json ResolvedOptions(const PipelineOptions& options);

// Runs the chain. InputError / ProcessingError from the stages (one line each); on error the
// run.json of a previous run in `out` is removed first, so no complete-looking result remains.
PipelineReport RunPipeline(const PipelineOptions& options);

// The run options for a `sagitta synth` dataset in `data` (its clip, subject, forces, truth, and
// calibration from its views and plane image with the boards and origin synth.json names),
// writing to `out`. InputError naming synth.json on a missing or malformed field.
PipelineOptions SynthDatasetOptions(const std::filesystem::path& data, const std::filesystem::path& out);

// The bundled sample: renders the default synthetic clip (`synth` options) into out/sample_data
// and runs the chain on it, calibrating from its checkerboard views and plane image, with its
// forces and subject, comparing with its truth.
PipelineReport RunSample(const std::filesystem::path& out, const SynthOptions& synth = {},
                         const HtmlReportOptions& html = {}, const ProgressCallback& progress = {});

// Compares a run's tracking and kinematics with a synth directory's truth (truth_px.csv,
// truth_angles.csv, truth_m.csv and, when present, truth_bone_angles.csv, truth_bone_m.csv).
TruthComparison CompareWithTruth(const std::filesystem::path& truth_dir, const TrackResult& track,
                                 const KinematicsResult& kinematics);

}  // namespace sagitta
