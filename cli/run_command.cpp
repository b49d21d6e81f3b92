// `sagitta run`: the whole chain (pipeline/pipeline.h), or the bundled sample with --sample. Its
// options are the stage commands' own names (calibrate, track, kinematics, dynamics), passed
// through to the same typed options.
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <opencv2/core/utils/logger.hpp>

#include "cli/calibrate_flags.h"
#include "cli/commands.h"
#include "cli/marker_options.h"
#include "cli/progress_printer.h"
#include "cli/output_policy.h"
#include "core/error.h"
#include "kinematics/preset.h"
#include "pipeline/pipeline.h"

namespace sagitta::cli {
namespace {

struct RunArgs {
  std::string video, calib, subject, forces, out;
  bool sample = false, quiet = false, json = false, no_exports = false, force = false;
  // calibrate (as `sagitta calibrate --intrinsics DIR ...`)
  std::string calib_images;
  CalibrateFlags cal;
  // track
  std::string rate = "25", marker = "auto", hsv_low, hsv_high, labels, landmarks;
  double threshold = -1;  // not given: as `sagitta track`
  int max_gap = 6, overlay_every = 1;
  bool no_overlays = false, no_overlay_video = false;
  // kinematics
  std::string walking_direction = "auto", anthropometry = "winter2009", derivatives = "spline";
  double cutoff_hz = 0.0, min_cutoff_hz = 2.0, max_cutoff_hz = 8.0;
  bool fit = true, cutoff_per_pass = false;
  // dynamics
  std::string plate_offset, force_cutoff = "same", convention = "winter", guided = "foot";
  double force_time_offset = 0.0, contact_threshold = 20.0;
  bool per_kg = false, no_forward = false;
  std::string drive = "rigid_inverse_dynamics";
  // --preset (kinematics/preset.h): applied first; the options given explicitly override it.
  std::string preset = "default";
  std::function<bool(const char*)> given;
  // report
  std::string chart_js, reference_dir;
};

double ParseNumber(const std::string& s, const char* option, const char* what) {
  std::istringstream in(s);
  double v = 0;
  if (!(in >> v) || !(in >> std::ws).eof()) throw InputError(Cat("option ", option, " = ", s, ": must be ", what));
  return v;
}

Eigen::Vector2d ParsePair(const std::string& text, const char* option, const char* what) {
  std::istringstream in(text);
  double x = NAN, y = NAN;
  char comma = 0;
  in >> x >> comma >> y;
  if (!in || comma != ',' || !(in >> std::ws).eof() || !std::isfinite(x) || !std::isfinite(y)) {
    throw InputError(Cat("option ", option, " = ", text, ": must be ", what));
  }
  return {x, y};
}

PipelineOptions ToOptions(const RunArgs& a) {
  PipelineOptions o;
  if (a.video.empty()) throw UsageError("sagitta run: a VIDEO argument is required (or --sample)");
  if (a.calib.empty() == a.calib_images.empty()) {
    throw UsageError(a.calib.empty()
                         ? "sagitta run: option --calib is required (a file from `sagitta calibrate`), or "
                           "--calib-images DIR --board COLSxROWS --square M --plane IMAGE --origin X,Y"
                         : "sagitta run: give --calib or --calib-images, not both");
  }
  if (a.subject.empty()) throw UsageError("sagitta run: option --subject is required");
  o.video = a.video;
  o.subject = a.subject;
  o.forces = a.forces;
  o.out = a.out;
  if (!a.calib.empty()) {
    o.calib_file = a.calib;
  } else {
    // As `sagitta calibrate --intrinsics DIR ...` (cli/calibrate_flags.h); the output path is the run's.
    CalibrateOptions c = ToCalibrateOptions(a.cal, a.calib_images, "");
    if (c.plane_image.empty() && c.plane_points.empty()) {
      throw InputError("sagitta run: --calib-images needs the walking plane: --plane IMAGE --origin X,Y (or --plane-points)");
    }
    o.calibrate = c;
  }
  // As `sagitta track` (cli/track_command.cpp).
  if (a.rate == "native") {
    o.track.sampling.native = true;
  } else {
    o.track.sampling.rate_hz = ParseNumber(a.rate, "--rate", "a rate in Hz or 'native'");
  }
  ApplyMarkerOptions(a.marker, a.hsv_low, a.hsv_high, a.threshold, &o.track.detector);  // as `sagitta track`
  if (!a.landmarks.empty()) o.track.landmarks = ParseLandmarkSet(a.landmarks);
  o.track.labels_csv = a.labels;
  o.track.max_gap_frames = a.max_gap;
  o.overlays = !a.no_overlays;
  o.overlay.every_n = a.overlay_every;
  o.overlay.video = !a.no_overlay_video;
  // As `sagitta kinematics` (cli/kinematics_command.cpp).
  const ProcessingPreset preset = ParseProcessingPreset(a.preset);
  ApplyPreset(preset, &o.kinematics);
  const bool all = preset == ProcessingPreset::kDefault;
  auto use = [&](const char* name) { return all || (a.given && a.given(name)); };
  if (use("--cutoff")) o.kinematics.cutoff_hz = a.cutoff_hz;
  if (use("--min-cutoff")) o.kinematics.min_cutoff_hz = a.min_cutoff_hz;
  if (use("--max-cutoff")) o.kinematics.max_cutoff_hz = a.max_cutoff_hz;
  if (a.given && a.given("--max-cutoff")) o.kinematics.max_cutoff_follows_rate = false;  // an explicit bound is kept
  if (use("--walking-direction")) o.kinematics.walking_direction = a.walking_direction;
  if (use("--anthropometry")) o.kinematics.anthropometry = ParseAnthropometricTable(a.anthropometry);
  if (use("--fit")) o.kinematics.consistent_fit = a.fit;
  if (use("--derivatives")) o.kinematics.derivatives = ParseDerivativeMethod(a.derivatives, "--derivatives");
  if (use("--cutoff-per-pass")) o.kinematics.filter.double_pass_correction = !a.cutoff_per_pass;
  // As `sagitta dynamics` (cli/dynamics_command.cpp).
  auto& d = o.dynamics;
  d.forces.time_offset_s = a.force_time_offset;
  d.forces.contact_threshold_N = a.contact_threshold;
  if (!a.plate_offset.empty()) {
    const Eigen::Vector2d p = ParsePair(a.plate_offset, "--plate-offset", "X,Y in metres (e.g. 0.5,0)");
    d.forces.plate_offset_x_m = p.x();
    d.forces.plate_offset_y_m = p.y();
  }
  dynamics::ApplyPreset(preset, &d);
  if (!use("--force-cutoff")) {
    // the preset's plate filtering stands
  } else if (a.force_cutoff == "same") {
    d.forces.cutoff_hz = -1.0;
  } else if (a.force_cutoff == "none") {
    d.forces.cutoff_hz = 0.0;
  } else {
    d.forces.cutoff_hz = ParseNumber(a.force_cutoff, "--force-cutoff", "same, none or a cut-off in Hz > 0");
    if (!(d.forces.cutoff_hz > 0)) {
      throw InputError(Cat("option --force-cutoff = ", a.force_cutoff, ": must be same, none or a cut-off in Hz > 0"));
    }
  }
  d.convention = dynamics::ParseMomentConvention(a.convention);
  d.per_kg = a.per_kg;
  d.forward_check = !a.no_forward;
  if (a.drive == "rigid_inverse_dynamics") {
    d.forward.drive = dynamics::ForwardDrive::kRigidInverseDynamics;
  } else if (a.drive == "given_loads") {
    d.forward.drive = dynamics::ForwardDrive::kGivenLoads;
  } else {
    throw InputError("option --forward-drive = " + a.drive + ": must be rigid_inverse_dynamics or given_loads");
  }
  if (a.guided == "foot") {
    d.forward.guided = dynamics::GuidedSegment::kFoot;
  } else if (a.guided == "root") {
    d.forward.guided = dynamics::GuidedSegment::kRoot;
  } else {
    throw InputError("option --forward-guided = " + a.guided + ": must be foot or root");
  }
  o.exports = !a.no_exports;
  if (!a.chart_js.empty()) o.html.chart_js = a.chart_js;
  if (!a.reference_dir.empty()) o.html.reference_dir = a.reference_dir;
  return o;
}

void PrintWhere(const PipelineReport& r) {
  std::cout << "results in " << r.out.string() << "/\n"
            << "  report:      " << r.report_html.string() << " (summary: " << r.report_md.string() << ")\n"
            << "  landmarks:   " << (r.out / "track" / "landmarks_px.csv").string() << " (overlays in track/overlays/)\n"
            << "  kinematics:  " << (r.out / "kinematics" / "angles.csv").string() << "\n";
  if (r.dynamics) std::cout << "  joint loads: " << (r.out / "dynamics" / "joint_loads.csv").string() << "\n";
  if (std::filesystem::exists(r.out / "export")) std::cout << "  OpenSim:     " << (r.out / "export").string() << "/\n";
  if (r.truth) {
    std::cout << "  vs truth:    markers " << r.truth->landmark_rms_px << " px RMS; joint angles RMS hip "
              << r.truth->hip_rms_deg << ", knee " << r.truth->knee_rms_deg << ", ankle " << r.truth->ankle_rms_deg
              << " deg\n";
  }
  for (const std::string& n : r.notes) std::cout << "  note: " << n << "\n";
  for (const std::string& w : r.warnings) std::cout << "  warning: " << w << "\n";
}

void PrintJson(const PipelineReport& r) {
  nlohmann::json j = {{"out", r.out.string()},
                      {"report", r.report_html.string()},
                      {"run_json", r.run_json.string()},
                      {"frames", r.track.frames.size()},
                      {"rate_hz", r.track.rate_hz},
                      {"cycles", r.kinematics.cycles.size()},
                      {"dynamics", r.dynamics.has_value()},
                      {"notes", r.notes},
                      {"warnings", r.warnings},
                      {"inputs", r.run.value("inputs", nlohmann::json::object())}};
  if (r.truth) {
    j["truth"] = {{"landmark_rms_px", r.truth->landmark_rms_px},
                  {"hip_rms_deg", r.truth->hip_rms_deg},
                  {"knee_rms_deg", r.truth->knee_rms_deg},
                  {"ankle_rms_deg", r.truth->ankle_rms_deg}};
  }
  std::cout << j.dump(2) << "\n";
}

}  // namespace

void AddRunCommand(CLI::App& root) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = root.add_subcommand(
      "run", "The whole chain: calibrate (or --calib), track VIDEO, kinematics, dynamics with the forces, "
             "OpenSim exports and report.html; or --sample: render the bundled synthetic clip and run it");
  cmd->add_option("video", a->video, "Side-view video of the walk");
  cmd->add_flag("--sample", a->sample, "Render and process the bundled sample clip (ignores the inputs)");
  cmd->add_option("--out", a->out, "Output directory")->required();
  cmd->add_option("--subject", a->subject, "Subject file (subject.yml)")->group("Inputs");
  cmd->add_option("--forces", a->forces, "Force-plate file (forces.csv); without it no joint loads")->group("Inputs");
  cmd->add_flag("--quiet", a->quiet, "No progress and no result listing (errors still on stderr)");
  cmd->add_flag("--json", a->json, "Print a machine-readable summary (JSON) on stdout");
  const char* cal = "Calibration (as `sagitta calibrate`)";
  cmd->add_option("--calib", a->calib, "Calibration file from `sagitta calibrate` (with a walking plane)")->group(cal);
  cmd->add_option("--calib-images", a->calib_images, "Instead of --calib: folder of checkerboard views (or a video "
                  "of the board) to calibrate from here")->group(cal);
  AddCalibrateFlags(cmd, &a->cal, cal);
  const char* trk = "Tracking (as `sagitta track`)";
  cmd->add_option("--rate", a->rate, "Tracking rate: Hz, or 'native'")->capture_default_str()->group(trk);
  cmd->add_option("--marker", a->marker, "auto | white | color (auto: decided from the clip, adaptive levels)")->capture_default_str()->group(trk);
  cmd->add_option("--hsv-low", a->hsv_low, "Color markers: lower HSV bound H,S,V")->group(trk);
  cmd->add_option("--hsv-high", a->hsv_high, "Color markers: upper HSV bound H,S,V")->group(trk);
  cmd->add_option("--threshold", a->threshold, "Fixed level 1..254 (default 200 with white; adaptive with auto)")->group(trk);
  cmd->add_option("--labels", a->labels, "CSV with approximate positions in one frame (manual labelling)")->group(trk);
  cmd->add_option("--landmarks", a->landmarks, "The landmarks carrying a marker, comma-separated (default all six)")->group(trk);
  cmd->add_option("--max-gap", a->max_gap, "Fill gaps of up to N frames")->capture_default_str()->group(trk);
  cmd->add_flag("--no-overlays", a->no_overlays, "Skip the overlay images and video")->group(trk);
  cmd->add_option("--overlay-every", a->overlay_every, "An overlay image every N frames (0 = none)")->group(trk);
  cmd->add_flag("--no-overlay-video", a->no_overlay_video, "Skip overlay.mp4")->group(trk);
  const char* kin = "Kinematics (as `sagitta kinematics`)";
  cmd->add_option("--cutoff", a->cutoff_hz, "Butterworth cut-off, Hz (0 = residual analysis)")->group(kin);
  cmd->add_option("--min-cutoff", a->min_cutoff_hz, "Lower clamp of residual-analysis cut-offs, Hz")->group(kin);
  cmd->add_option("--max-cutoff", a->max_cutoff_hz, "Upper clamp, Hz (default: 8, raised above ~120 Hz sampling: 13 at 200 Hz)")->group(kin);
  cmd->add_option("--walking-direction", a->walking_direction, "auto | left_to_right | right_to_left")->group(kin);
  cmd->add_option("--anthropometry", a->anthropometry, "winter2009 | winter_appendix_a")->group(kin);
  cmd->add_option("--derivatives", a->derivatives, "spline | central_difference")->group(kin);
  cmd->add_flag("--cutoff-per-pass", a->cutoff_per_pass, "Cut-off is -3 dB of each filter pass")->group(kin);
  cmd->add_flag("--fit,!--no-fit", a->fit, "Apply the kinematically consistent fit (default)")->group(kin);
  const char* dyn = "Dynamics (as `sagitta dynamics`)";
  cmd->add_option("--force-time-offset", a->force_time_offset, "Seconds added to the forces' time")->group(dyn);
  cmd->add_option("--plate-offset", a->plate_offset, "X,Y added to the COP, m")->group(dyn);
  cmd->add_option("--contact-threshold", a->contact_threshold, "Contact below this vertical force, N")
      ->capture_default_str()->group(dyn);
  cmd->add_option("--force-cutoff", a->force_cutoff, "same | none | Hz")->capture_default_str()->group(dyn);
  cmd->add_option("--convention", a->convention, "Moment sign convention: winter | clinical")
      ->capture_default_str()->group(dyn);
  cmd->add_flag("--per-kg", a->per_kg, "Loads per kg body mass in the files")->group(dyn);
  cmd->add_flag("--no-forward", a->no_forward, "Skip the forward-dynamics check")->group(dyn);
  cmd->add_option("--forward-guided", a->guided, "foot | root")->capture_default_str()->group(dyn);
  cmd->add_option("--forward-drive", a->drive, "rigid_inverse_dynamics | given_loads (as `sagitta dynamics`)")
      ->capture_default_str()->group(dyn);
  cmd->add_option("--preset", a->preset,
                  "default | winter (Winter's Appendix A processing on kinematics and dynamics: 6 Hz per pass, "
                  "central differences, no fit, winter_appendix_a anthropometry, plate data unfiltered; "
                  "explicit options override it)")
      ->capture_default_str()->group(kin);
  a->given = [cmd](const char* name) {
    const CLI::Option* opt = cmd->get_option_no_throw(name);
    return opt != nullptr && opt->count() > 0;
  };
  const char* rep = "Report";
  cmd->add_flag("--no-exports", a->no_exports, "Skip the OpenSim exports (export/)")->group(rep);
  cmd->add_option("--chart-js", a->chart_js, "Chart.js file to inline (default: Debian's libjs-chart.js)")->group(rep);
  cmd->add_option("--reference-dir", a->reference_dir, "Folder with winter/ and norms/ reference curves")->group(rep);
  AddForceFlag(cmd, &a->force);
  cmd->callback([a] {
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    ProgressPrinter progress(a->quiet || a->json);
    PipelineReport r;
    // The outputs are staged and published only when the whole run succeeded (core/output_dir.h).
    std::unique_ptr<StagedOutput> out;
    if (a->sample) {
      HtmlReportOptions html;
      if (!a->chart_js.empty()) html.chart_js = a->chart_js;
      out = std::make_unique<StagedOutput>(a->out, std::vector<std::filesystem::path>{}, RunOutputPolicy(a->force));
      r = RunSample(out->path(), {}, html, progress.Callback());
    } else {
      PipelineOptions o = ToOptions(*a);
      std::vector<std::filesystem::path> inputs = {o.video, o.calib_file, o.subject, o.forces};
      if (o.calibrate) {
        inputs.push_back(o.calibrate->intrinsics_input);
        inputs.push_back(o.calibrate->plane_image);
        inputs.push_back(o.calibrate->plane_points);
      }
      out = std::make_unique<StagedOutput>(a->out, inputs, RunOutputPolicy(a->force));
      o.out = out->path();
      o.progress = progress.Callback();
      r = RunPipeline(o);
    }
    out->Commit();
    ReportForeignEntries(*out);
    r.report_md = out->target() / PathRelativeTo(r.report_md, r.out);
    r.report_html = out->target() / PathRelativeTo(r.report_html, r.out);
    r.run_json = out->target() / PathRelativeTo(r.run_json, r.out);
    r.out = out->target();
    if (a->json) {
      PrintJson(r);
    } else if (!a->quiet) {
      PrintWhere(r);
    }
  });
}

}  // namespace sagitta::cli
