// `sagitta kinematics LANDMARKS.csv [--calib calib.yml] --subject subject.yml --out DIR`:
// options -> KinematicsOptions -> ComputeKinematics -> WriteKinematicsDir (kinematics/kinematics.h,
// docs/kinematics.md).
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "calibration/camera_model.h"
#include "cli/commands.h"
#include "cli/output_policy.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/subject.h"
#include "kinematics/input_checks.h"
#include "kinematics/kinematics.h"
#include "kinematics/pixel_input.h"
#include "kinematics/preset.h"
#include "tracker/tracker.h"

namespace sagitta::cli {
namespace {

struct KinematicsArgs {
  std::string landmarks, calib, subject, out, map, forces;
  std::string walking_direction = "auto", anthropometry = "winter2009", derivatives = "spline";
  double cutoff_hz = 0.0, min_cutoff_hz = 2.0, max_cutoff_hz = 8.0;
  std::string preset = "default";
  bool fit = true;
  bool cutoff_per_pass = false;
  // Options given explicitly on the command line (they override the preset).
  std::function<bool(const char*)> given;
  bool force = false;
};

void Run(const KinematicsArgs& a) {
  // The preset first, then every option the user gave explicitly (or, without a preset, the
  // flag defaults, which are KinematicsOptions' own).
  KinematicsOptions o;
  const ProcessingPreset preset = ParseProcessingPreset(a.preset);
  ApplyPreset(preset, &o);
  const bool all = preset == ProcessingPreset::kDefault;
  if (all || a.given("--cutoff")) o.cutoff_hz = a.cutoff_hz;
  if (all || a.given("--min-cutoff")) o.min_cutoff_hz = a.min_cutoff_hz;
  if (all || a.given("--max-cutoff")) o.max_cutoff_hz = a.max_cutoff_hz;
  if (a.given("--max-cutoff")) o.max_cutoff_follows_rate = false;  // an explicit bound is kept
  if (all || a.given("--walking-direction")) o.walking_direction = a.walking_direction;
  if (all || a.given("--anthropometry")) o.anthropometry = ParseAnthropometricTable(a.anthropometry);
  if (all || a.given("--fit")) o.consistent_fit = a.fit;
  if (all || a.given("--derivatives")) o.derivatives = ParseDerivativeMethod(a.derivatives, "--derivatives");
  if (all || a.given("--cutoff-per-pass")) o.filter.double_pass_correction = !a.cutoff_per_pass;
  o.Check();
  StagedOutput out(a.out, {a.landmarks, a.calib, a.subject, a.forces}, KinematicsOutputPolicy(a.force));

  const ColumnMap map = a.map.empty() ? ColumnMap{} : ColumnMap::Parse(a.map);
  LandmarkTable lm = ReadLandmarksMapped(a.landmarks, map);
  CheckTimeBase(lm.time_s, a.landmarks, kLandmarkRates);
  if (lm.unit == "px") {
    if (a.calib.empty()) {
      throw InputError(Cat(a.landmarks, ": landmarks are in px: --calib calib.yml needed to map them to metres"));
    }
    // Pixel landmarks from `sagitta track`: its track.json says whether the camera moved.
    CheckFixedCameraOfTrackFile(a.landmarks, "mapping pixels to metres with --calib");
    lm = LandmarksPixelToLab(lm, ReadCalibrationFile(a.calib), a.calib);
  } else if (!a.calib.empty()) {
    throw InputError(Cat(a.landmarks, ": landmarks are already in ", lm.unit, " but --calib was given"));
  }
  const Subject subject = ReadSubjectYaml(a.subject);
  CheckKinematicsInputs(lm, subject, o, a.landmarks, a.map.empty() ? "" : "a swapped --map entry?");
  std::unique_ptr<TimeSeries> forces;
  if (!a.forces.empty()) {
    CsvReadOptions fo;
    fo.required_columns = {"fy_N"};
    forces = std::make_unique<TimeSeries>(ReadTimeSeriesCsv(a.forces, fo));
    CheckTimeBase(forces->time_s(), a.forces, kForceRates);
  }
  const KinematicsResult r = NamingSource(a.landmarks, [&] { return ComputeKinematics(lm, subject, o, forces.get()); });
  WriteKinematicsDir(out.path(), r);
  out.Commit();
  ReportForeignEntries(out);

  std::cout << "kinematics: " << r.time_s.size() << " frames at " << r.sample_rate_hz << " Hz, walking "
            << r.walking_direction << ", " << r.model.size() << " segments";
  if (!r.missing.empty()) {
    std::cout << " (missing:";
    for (const auto& m : r.missing) std::cout << " " << m.name;
    std::cout << ")";
  }
  std::cout << "; consistent fit " << r.consistent_fit_note << "\n";
  for (const std::string& w : r.warnings) std::cerr << "warning: kinematics: " << w << "\n";
  std::cout << "wrote " << a.out << "/{landmarks_m,segments,angles,cycles,residuals}.csv and kinematics.json\n";
}

}  // namespace

void AddKinematicsCommand(CLI::App& root) {
  auto args = std::make_shared<KinematicsArgs>();
  CLI::App* cmd = root.add_subcommand(
      "kinematics", "filter landmarks, fit the biomodel, compute segment and joint kinematics (docs/kinematics.md)");
  cmd->add_option("landmarks", args->landmarks, "landmark CSV (px with --calib, or m / cm / mm)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--calib", args->calib, "calibration file (calib.yml) for px landmarks")->check(CLI::ExistingFile);
  cmd->add_option("--subject", args->subject, "subject file (subject.yml)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--map", args->map,
                  "rename markers, e.g. ribcage=shoulder,hip=trochanter,knee=condyle,ankle=malleolus,"
                  "met5=metatarsal (Winter's Table A.1)");
  cmd->add_option("--forces", args->forces, "forces.csv (lab frame) for gait events")->check(CLI::ExistingFile);
  cmd->add_option("--cutoff", args->cutoff_hz, "Butterworth cut-off for every coordinate, Hz (0 = residual analysis per coordinate; below 32 Hz sampling, where it does not apply, --max-cutoff for all)");
  cmd->add_option("--min-cutoff", args->min_cutoff_hz, "lower clamp of residual-analysis cut-offs, Hz");
  cmd->add_option("--max-cutoff", args->max_cutoff_hz,
                  "upper clamp of residual-analysis cut-offs, Hz (default: 8, raised above ~120 Hz sampling to the rate optimum, 13 at 200 Hz)");
  cmd->add_option("--walking-direction", args->walking_direction, "auto | left_to_right | right_to_left");
  cmd->add_option("--anthropometry", args->anthropometry, "winter2009 | winter_appendix_a");
  cmd->add_option("--derivatives", args->derivatives,
                  "spline (analytic cubic-spline derivatives, default) | central_difference (Winter's "
                  "three-point differences; run ends from the spline)");
  cmd->add_flag("--cutoff-per-pass", args->cutoff_per_pass,
                "the cut-off is -3 dB of each filter pass (Winter's Appendix A design, no double-pass "
                "correction) instead of -3 dB of the whole zero-lag filter");
  cmd->add_flag("--fit,!--no-fit", args->fit,
                "apply the kinematically consistent fit to the outputs (default; --no-fit: outputs are the "
                "filtered markers, the fit's lengths and residual RMS are still reported in kinematics.json)");
  cmd->add_option("--preset", args->preset,
                  "default | winter (Winter's Appendix A processing: 6 Hz per pass, central differences, no fit, "
                  "winter_appendix_a anthropometry; explicit options override it)");
  args->given = [cmd](const char* name) {
    const CLI::Option* opt = cmd->get_option_no_throw(name);
    return opt != nullptr && opt->count() > 0;
  };
  AddForceFlag(cmd, &args->force);
  cmd->callback([args] { Run(*args); });
}

}  // namespace sagitta::cli
