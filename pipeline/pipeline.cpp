#include "pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "core/output_dir.h"
#include "core/landmark_table.h"
#include "core/subject.h"
#include "core/time_series.h"
#include "dynamics/input_checks.h"
#include "kinematics/input_checks.h"
#include "kinematics/pixel_input.h"
#include "pipeline/opensim_export.h"
#include "pipeline/report.h"
#include "pipeline/sha256.h"
#include "tracker/track_score.h"

namespace sagitta {
namespace fs = std::filesystem;

void PipelineOptions::Check() const {
  SAGITTA_CHECK_OPTION(!video.empty(), "video", "(empty)", "a video file");
  SAGITTA_CHECK_OPTION(!subject.empty(), "subject", "(empty)", "a subject.yml file");
  SAGITTA_CHECK_OPTION(!out.empty(), "out", "(empty)", "an output directory");
  SAGITTA_CHECK_OPTION(calib_file.empty() != !calibrate.has_value(), "calib",
                       calib_file.empty() ? "(none)" : calib_file.string(),
                       "either a calibration file or calibration views, not both or neither");
  track.Check();
  if (overlays) overlay.Check();
  kinematics.Check();
  dynamics.Check();
  html.Check();
  if (calibrate) {
    // `out` is set by RunPipeline; check the rest with a placeholder.
    CalibrateOptions c = *calibrate;
    c.out = out / "calibration" / "calib.yml";
    c.Check();
  }
}

namespace {

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double Rms(const std::vector<double>& e) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : e) {
    if (!std::isfinite(x)) continue;
    s += x * x;
    ++n;
  }
  return n ? std::sqrt(s / n) : std::nan("");
}

}  // namespace

TruthComparison CompareWithTruth(const fs::path& truth_dir, const TrackResult& track,
                                 const KinematicsResult& kin) {
  TruthComparison c;
  c.truth_dir = truth_dir;
  CsvReadOptions framed;
  framed.require_frame = true;
  // Marker positions: the one tracker-scoring helper (tracker/track_score.h).
  const TrackScore score = ScoreTrack(TrackTable(track), ReadTimeSeriesCsv(truth_dir / "truth_px.csv", framed));
  c.landmark_rms_px = score.rms_px;
  c.landmark_max_px = score.max_px;
  c.tracked_hidden = score.hidden_tracked;

  auto joint_rms = [&](const TimeSeries& truth, const std::string& key, const std::string& column) {
    std::map<long long, std::size_t> angle_row;
    for (std::size_t r = 0; r < truth.rows(); ++r) angle_row[truth.frame()[r]] = r;
    const auto it = kin.joint_angles_rad.find(key);
    if (it == kin.joint_angles_rad.end()) return std::nan("");
    std::vector<double> e;
    const std::vector<double>& tv = truth.Column(column);
    for (std::size_t i = 0; i < kin.frame.size(); ++i) {
      const auto r = angle_row.find(kin.frame[i]);
      if (r == angle_row.end()) continue;
      // Resampled onto a uniform grid (KinematicsResult::time_grid_note): the row's values are at
      // its grid time, within half a step of its frame's; the truth is taken there, linearly
      // between the truth's samples.
      const double truth_deg =
          kin.time_grid_note.empty() ? tv[r->second] : InterpolateLinear(truth.time_s(), tv, kin.time_s[i]);
      e.push_back(it->second[i] * 180.0 / M_PI - truth_deg);
    }
    return Rms(e);
  };
  const TimeSeries marker_angles = ReadTimeSeriesCsv(truth_dir / "truth_angles.csv", framed);
  c.hip_marker_rms_deg = joint_rms(marker_angles, "hip_flexion", "hip_flexion_deg");
  c.knee_marker_rms_deg = joint_rms(marker_angles, "knee_flexion", "knee_flexion_deg");
  c.ankle_marker_rms_deg = joint_rms(marker_angles, "ankle_dorsiflexion", "ankle_dorsiflexion_deg");
  const fs::path bone_angles_path = truth_dir / "truth_bone_angles.csv";
  if (fs::exists(bone_angles_path)) {
    const TimeSeries bone_angles = ReadTimeSeriesCsv(bone_angles_path, framed);
    c.angle_truth = "bone";
    c.hip_rms_deg = joint_rms(bone_angles, "hip_flexion", "hip_flexion_deg");
    c.knee_rms_deg = joint_rms(bone_angles, "knee_flexion", "knee_flexion_deg");
    c.ankle_rms_deg = joint_rms(bone_angles, "ankle_dorsiflexion", "ankle_dorsiflexion_deg");
  } else {
    c.angle_truth = "markers";
    c.hip_rms_deg = c.hip_marker_rms_deg;
    c.knee_rms_deg = c.knee_marker_rms_deg;
    c.ankle_rms_deg = c.ankle_marker_rms_deg;
  }

  auto length_errors = [&](const LandmarkTable& truth) {
    std::vector<std::pair<std::string, double>> out;
    for (const auto& [name, seg] : kin.model) {
      const auto a = ParseLandmark(seg.proximal), b = ParseLandmark(seg.distal);
      if (!a || !b || !truth.Present(*a) || !truth.Present(*b)) continue;
      std::vector<double> d(truth.rows());
      for (std::size_t r = 0; r < truth.rows(); ++r) {
        d[r] = std::hypot(truth.x[LandmarkIndex(*a)][r] - truth.x[LandmarkIndex(*b)][r],
                          truth.y[LandmarkIndex(*a)][r] - truth.y[LandmarkIndex(*b)][r]);
      }
      out.emplace_back(name, seg.length_m - Median(d));
    }
    return out;
  };
  c.length_error_m = length_errors(ReadLandmarkCsv(truth_dir / "truth_m.csv"));
  if (fs::exists(truth_dir / "truth_bone_m.csv")) {
    c.bone_length_error_m = length_errors(ReadLandmarkCsv(truth_dir / "truth_bone_m.csv"));
  }
  return c;
}

namespace {

nlohmann::json FileHash(const fs::path& p) {
  return {{"path", p.string()}, {"sha256", Sha256File(p)}};
}

void RequireFile(const fs::path& p, const char* option) {
  if (!fs::is_regular_file(p)) throw InputError(Cat("option ", option, " = ", p.string(), ": no such file"));
}

// The calibration views of a folder, in name order (what RunCalibrate reads).
std::vector<fs::path> ViewFiles(const fs::path& dir) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

nlohmann::json InputHashes(const PipelineOptions& o) {
  nlohmann::json j;
  RequireFile(o.video, "video");
  j["video"] = FileHash(o.video);
  RequireFile(o.subject, "subject");
  j["subject"] = FileHash(o.subject);
  if (!o.forces.empty()) {
    RequireFile(o.forces, "forces");
    j["forces"] = FileHash(o.forces);
  }
  if (!o.calib_file.empty()) {
    RequireFile(o.calib_file, "calib");
    j["calib"] = FileHash(o.calib_file);
  }
  if (o.calibrate) {
    const fs::path& in = o.calibrate->intrinsics_input;
    if (fs::is_directory(in)) {
      nlohmann::json views = nlohmann::json::array();
      for (const fs::path& f : ViewFiles(in)) views.push_back(FileHash(f));
      j["calibration_images"] = views;
    } else {
      RequireFile(in, "calib-images");
      j["calibration_video"] = FileHash(in);
    }
    if (!o.calibrate->plane_image.empty()) {
      RequireFile(o.calibrate->plane_image, "plane");
      j["plane_image"] = FileHash(o.calibrate->plane_image);
    }
    if (!o.calibrate->plane_points.empty()) j["plane_points"] = FileHash(o.calibrate->plane_points);
  }
  if (!o.track.labels_csv.empty()) {
    RequireFile(o.track.labels_csv, "labels");
    j["labels"] = FileHash(o.track.labels_csv);
  }
  return j;
}

nlohmann::json ResolvedOptions(const PipelineOptions& o) {
  nlohmann::json j;
  if (o.calibrate) {
    const CalibrateOptions& c = *o.calibrate;
    j["calibrate"] = {{"board", c.intrinsics.board.ToString()},
                      {"square_m", c.intrinsics.board.square_m},
                      {"model", c.intrinsics.model == DistortionModel::kStandard ? "default" : "rational"},
                      {"fix_aspect", c.intrinsics.fix_aspect},
                      {"detector", c.intrinsics.detect.detector == CornerDetector::kClassic ? "classic" : "sb"},
                      {"subpix_window", c.intrinsics.detect.subpix_half_window_px},
                      {"drop_outliers", c.intrinsics.drop_outliers},
                      {"max_views", c.intrinsics.max_views},
                      {"min_views", c.intrinsics.min_views},
                      {"min_coverage", c.intrinsics.min_coverage},
                      {"max_edge_width_px", c.intrinsics.max_edge_width_px},
                      {"check_images", c.check_images}};
    if (!c.plane_image.empty()) {
      j["calibrate"]["plane_board"] = c.plane.board.ToString();
      j["calibrate"]["plane_square_m"] = c.plane.board.square_m;
      j["calibrate"]["origin_m"] = {c.plane.origin_m.x(), c.plane.origin_m.y()};
      j["calibrate"]["plane_method"] = c.plane.method == PlaneMethod::kPose ? "pose" : "homography";
    }
  }
  const TrackOptions& t = o.track;
  j["track"] = {{"rate", t.sampling.native ? nlohmann::json("native") : nlohmann::json(t.sampling.rate_hz)},
                {"marker", t.detector.marker == MarkerKind::kWhite ? "white" : "color"},
                {"threshold", t.detector.threshold},
                {"hsv_low", {t.detector.hsv_low[0], t.detector.hsv_low[1], t.detector.hsv_low[2]}},
                {"hsv_high", {t.detector.hsv_high[0], t.detector.hsv_high[1], t.detector.hsv_high[2]}},
                {"labels", t.labels_csv.string()},
                {"max_gap_frames", t.max_gap_frames}};
  j["overlays"] = o.overlays;
  if (o.overlays) j["overlay"] = {{"every", o.overlay.every_n}, {"video", o.overlay.video}};
  const KinematicsOptions& k = o.kinematics;
  j["kinematics"] = {{"cutoff_hz", k.cutoff_hz},
                     {"min_cutoff_hz", k.min_cutoff_hz},
                     {"max_cutoff_hz", k.max_cutoff_hz},
                     {"cutoff_per_pass", !k.filter.double_pass_correction},
                     {"walking_direction", k.walking_direction},
                     {"anthropometry", k.anthropometry == AnthropometricTable::kWinter2009 ? "winter2009"
                                                                                             : "winter_appendix_a"},
                     {"derivatives", k.derivatives == DerivativeMethod::kSpline ? "spline" : "central_difference"},
                     {"fit", k.consistent_fit}};
  const dynamics::DynamicsOptions& d = o.dynamics;
  j["dynamics"] = {{"force_time_offset_s", d.forces.time_offset_s},
                   {"plate_offset_m", {d.forces.plate_offset_x_m, d.forces.plate_offset_y_m}},
                   {"contact_threshold_N", d.forces.contact_threshold_N},
                   {"force_cutoff_hz", d.forces.cutoff_hz},
                   {"convention", dynamics::MomentConventionName(d.convention)},
                   {"per_kg", d.per_kg},
                   {"forward_check", d.forward_check},
                   {"forward_guided", d.forward.guided == dynamics::GuidedSegment::kFoot ? "foot" : "root"}};
  j["exports"] = o.exports;
  return j;
}

PipelineReport RunPipeline(const PipelineOptions& options) {
  options.Check();
  PipelineReport rep;
  rep.out = options.out;
  rep.run_json = options.out / "run.json";
  const bool with_forces = !options.forces.empty();
  const int total = 5 + (options.overlays ? 1 : 0) + (with_forces ? 1 : 0) + (options.exports ? 1 : 0);
  int done = 0;
  auto stage = [&](const char* name) {
    if (options.progress) options.progress({"run", name, done, total, false});
  };
  auto stage_done = [&](const char* name) {
    ++done;
    if (options.progress) options.progress({"run", name, done, total, true});
  };

  // 0. Inputs: every file hashed and the subject and forces read BEFORE the long stages, so a bad
  // subject or forces file fails in a second rather than after the tracking.
  stage("checking inputs");
  std::vector<std::string> input_warnings;  // the stages' plausibility warnings, first in the report
  std::error_code ec;
  fs::remove(rep.run_json, ec);  // an interrupted or failed re-run must not look complete
  nlohmann::json run;
  run["inputs"] = InputHashes(options);
  run["options"] = ResolvedOptions(options);
  const Subject subject = ReadSubjectYaml(options.subject);
  std::optional<TimeSeries> forces_ts;
  std::optional<dynamics::ForceRecord> force_record;
  if (with_forces) {
    CsvReadOptions fo;
    fo.required_columns = {"fy_N"};  // as `sagitta kinematics --forces`
    forces_ts = ReadTimeSeriesCsv(options.forces, fo);
    force_record = dynamics::ReadForcesCsv(options.forces);
    dynamics::CheckForceRecord(*force_record, options.forces.string(), options.dynamics.forces);
  }
  EnsureDirectory(options.out);
  stage_done("checking inputs");

  // 1. Calibration.
  stage("calibration");
  fs::path calib_path = options.calib_file;
  if (options.calibrate) {
    CalibrateOptions c = *options.calibrate;
    EnsureDirectory(options.out / "calibration");
    c.out = options.out / "calibration" / "calib.yml";
    const CalibrateReport cr = RunCalibrate(c);
    rep.camera = cr.model;
    calib_path = c.out;
    run["calibration"] = {{"file", "calibration/calib.yml"}, {"summary", cr.summary}};
  } else {
    rep.camera = ReadCalibrationFile(options.calib_file);
    run["calibration"] = {{"file", options.calib_file.string()}};
  }
  if (!rep.camera.has_plane) {
    throw InputError(Cat(calib_path.string(), ": no walking-plane homography; calibrate with --plane"));
  }
  stage_done("calibration");

  // 2. Tracking (as `sagitta track VIDEO --calib calib.yml`).
  stage("tracking");
  TrackOptions track = options.track;
  track.progress = options.progress;  // frame progress of tracking and overlays, inside the stages'
  track.expected_image_size = cv::Size(rep.camera.image_width, rep.camera.image_height);
  rep.track = TrackVideo(options.video, track);
  CheckFixedCamera(rep.track, "sagitta run (a calibration of the walking plane, metres)");
  const fs::path track_dir = options.out / "track";
  EnsureDirectory(track_dir);
  {  // paths inside the run directory are recorded relative to it (the outputs are staged)
    TrackResult recorded = rep.track;
    recorded.video = PathRelativeTo(rep.track.video, options.out);
    WriteTrackOutputs(track_dir, recorded, track);
  }
  stage_done("tracking");
  if (options.overlays) {
    stage("overlays");
    WriteOverlays(rep.track, track, options.overlay, track_dir / "overlays");
    stage_done("overlays");
  }

  // 3. Kinematics (as `sagitta kinematics track/landmarks_px.csv --calib calib.yml`).
  stage("kinematics");
  const LandmarkTable px = ReadLandmarkCsv(track_dir / "landmarks_px.csv");
  const LandmarkTable lab = LandmarksPixelToLab(px, rep.camera, calib_path.string());
  // As `sagitta kinematics` checks its input: units (segment lengths against the subject), body
  // order, time base and cut-offs; a wrong plane calibration shows here as implausible lengths.
  const std::string lab_source =
      Cat((track_dir / "landmarks_px.csv").string(), " (in metres through ", calib_path.string(), ")");
  CheckKinematicsInputs(lab, subject, options.kinematics, lab_source,
                        "a wrong walking-plane calibration or a swapped label?");
  rep.kinematics = NamingSource(lab_source, [&] {
    return ComputeKinematics(lab, subject, options.kinematics, forces_ts ? &*forces_ts : nullptr);
  });
  WriteKinematicsDir(options.out / "kinematics", rep.kinematics);
  stage_done("kinematics");

  // 4. Dynamics (as `sagitta dynamics --kinematics DIR`: from the files just written).
  if (with_forces) {
    stage("dynamics");
    const KinematicsResult kin_files = ReadKinematicsDir(options.out / "kinematics");
    for (std::string& w : dynamics::CheckDynamicsInputs(*force_record, kin_files, subject, options.dynamics.forces,
                                                        options.subject.string(), (options.out / "kinematics").string())) {
      input_warnings.push_back(std::move(w));
    }
    rep.dynamics = NamingSource((options.out / "kinematics").string(), [&] {
      return dynamics::ComputeDynamics(kin_files, *force_record, subject, options.dynamics);
    });
    dynamics::WriteDynamicsDir(options.out / "dynamics", *rep.dynamics, options.dynamics);
    stage_done("dynamics");
  } else {
    rep.notes.push_back("no forces file: joint loads not computed");
  }

  // 5. OpenSim exports.
  if (options.exports) {
    stage("exports");
    OpenSimExportInput in{&rep.kinematics, rep.dynamics ? &*rep.dynamics : nullptr,
                          force_record ? &*force_record : nullptr, &options.dynamics.forces};
    run["exports"] = WriteOpenSimExports(options.out / "export", in);
    stage_done("exports");
  }

  // 6. Truth comparison (synthetic clips) and the reports.
  stage("report");
  if (!options.truth_dir.empty()) rep.truth = CompareWithTruth(options.truth_dir, rep.track, rep.kinematics);
  rep.warnings = ReportWarnings(rep, force_record ? &*force_record : nullptr, options.dynamics.forces);
  rep.warnings.insert(rep.warnings.begin(), input_warnings.begin(), input_warnings.end());
  rep.report_md = WriteReport(options.out, rep);
  HtmlReportOptions html = options.html;
  html.convention = options.dynamics.convention;
  rep.report_html = WriteHtmlReport(options.out, rep, html);
  WriteJsonFile(options.out / "trial_summary.json", TrialSummary(rep, options.dynamics.convention));
  stage_done("report");

  run["video"] = options.video.string();
  run["subject"] = options.subject.string();
  run["forces"] = options.forces.string();
  run["track_rate_hz"] = rep.track.rate_hz;
  run["notes"] = rep.notes;
  run["warnings"] = rep.warnings;
  // Paths of outputs relative to the run directory: the same run elsewhere writes the same run.json.
  run["report"] = "report.html";
  run["report_md"] = "report.md";
  rep.run = run;
  WriteJsonFile(rep.run_json, run);
  return rep;
}

PipelineOptions SynthDatasetOptions(const fs::path& data, const fs::path& out) {
  // The boards used by synth (synth.json "calibration": views and plane boards may differ).
  const fs::path synth_json = data / "synth.json";
  const nlohmann::json meta = ReadJsonFile(synth_json);
  auto board_of = [&](const char* which) {
    BoardSpec board;
    try {
      const nlohmann::json& b = meta.at("calibration").at(which);
      const std::string spec = b.at("board").get<std::string>();
      if (std::sscanf(spec.c_str(), "%dx%d", &board.columns, &board.rows) != 2) {
        throw InputError(Cat(synth_json.string(), ": field 'calibration.", which, ".board': '", spec,
                             "' is not like 9x6"));
      }
      board.square_m = b.at("square_m").get<double>();
    } catch (const nlohmann::json::exception&) {
      throw InputError(Cat(synth_json.string(), ": missing field 'calibration.", which, ".board/square_m'"));
    }
    return board;
  };
  const nlohmann::json& origin = meta["calibration"]["plane"]["origin_m"];
  if (!origin.is_array() || origin.size() != 2) {
    throw InputError(Cat(synth_json.string(), ": field 'calibration.plane.origin_m' must be [X, Y]"));
  }

  PipelineOptions o;
  o.video = data / "clip.mp4";
  o.subject = data / "subject.yml";
  o.forces = data / "forces.csv";
  o.out = out;
  o.truth_dir = data;
  CalibrateOptions c;
  c.intrinsics_input = data / "calib" / "views";
  c.plane_image = data / "calib" / "plane.png";
  c.intrinsics.board = board_of("views");
  c.plane.board = board_of("plane");
  c.plane.origin_m = Eigen::Vector2d(origin[0].get<double>(), origin[1].get<double>());
  o.calibrate = c;
  return o;
}

PipelineReport RunSample(const fs::path& out, const SynthOptions& synth, const HtmlReportOptions& html,
                         const ProgressCallback& progress) {
  html.Check();  // before the rendering: a missing Chart.js fails in a second
  const fs::path data = out / "sample_data";
  EnsureDirectory(out);
  SynthesizeDataset(synth, data);

  PipelineOptions o = SynthDatasetOptions(data, out);
  o.html = html;
  o.progress = progress;
  return RunPipeline(o);
}

}  // namespace sagitta
