// The kinematics stage (issue 5): landmark trajectories in lab metres -> walking frame, zero-lag
// Butterworth filtering (per-coordinate cut-off from residual analysis or given), optional
// kinematically consistent fit (kinematics/consistent_fit.h), cubic splines with analytic
// derivatives, segment models (Winter's table or the subject file), segment angles / angular
// velocities / accelerations and CM position / velocity / acceleration, joint angles, gait events
// and cycle-normalised curves. Files: WriteKinematicsDir / ReadKinematicsDir (docs/kinematics.md).
//
// Frames and units: walking frame of docs/conventions.md (x in the walking direction, y up,
// metres); time in seconds as in the input; angles in radians in memory (degrees in files),
// counter-clockwise from +x, Winter's definitions:
//   hat   along trochanter -> shoulder      thigh along condyle -> trochanter
//   leg   along malleolus -> condyle        foot  along heel -> metatarsal
//   hip flexion = thigh - hat, knee flexion = thigh - leg, ankle dorsiflexion = foot - leg + 90 deg.
// (These definitions, the segments' default ends and the chain topology live in ONE table:
// kinematics/body_model.h.)
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/landmark_table.h"
#include "core/subject.h"
#include "core/time_series.h"
#include "kinematics/anthropometry.h"
#include "kinematics/body_model.h"
#include "kinematics/butterworth.h"
#include "kinematics/consistent_fit.h"
#include "kinematics/derivatives.h"
#include "kinematics/spline.h"

namespace sagitta {

// ------------------------------------------------------------------------------------------------
// Options

// ConsistentFitOptions with landmark_sigma_m = kSkinArtefactSigmaM (the rest at its defaults).
inline ConsistentFitOptions ArtefactWeightedFitOptions() {
  ConsistentFitOptions f;
  f.landmark_sigma_m = kSkinArtefactSigmaM;
  return f;
}

struct KinematicsOptions {
  // Butterworth cut-off for every coordinate, Hz; 0 = per coordinate from residual analysis.
  double cutoff_hz = 0.0;
  // Residual analysis search (candidate cut-offs, tail model); the filter it tries is `filter`.
  ResidualSearchOptions residual;
  // Residual-analysis cut-offs are clamped to [min_cutoff_hz, MaxCutoffHz(sample rate)] (the
  // clamp is reported in kinematics.json). 2-8 Hz is the walking range; with
  // max_cutoff_follows_rate (the default) the upper bound is max(max_cutoff_hz, the optimum
  // cut-off for accelerations at that sample rate, RateOptimumCutoffHz: Yu et al. 1999), so it is
  // 8 Hz up to ~120 Hz (every walking clip and Winter's 70 Hz) and 13 Hz at 200 Hz, where
  // running impacts carry content above 8 Hz (dynamics/running_impact_test.cpp). false: the
  // bound is max_cutoff_hz as given (the CLI sets false when --max-cutoff is given).
  double min_cutoff_hz = 2.0;
  double max_cutoff_hz = 8.0;
  bool max_cutoff_follows_rate = true;
  // The upper clamp used at `sample_rate_hz` (above; also capped at 0.45 x the rate).
  double MaxCutoffHz(double sample_rate_hz) const;
  // Residual analysis needs a band where the data hold noise only: it fits its noise line over
  // [residual.tail_start_fraction x Nyquist, Nyquist]. When that band starts below max_cutoff_hz
  // (the top of the walking range: gait content reaches it), the line is fitted to gait, not
  // noise, and the analysis cuts gait off (at 25 Hz: band from 6.25 Hz, choices 5.4-6.1 Hz; the
  // hip moment 11.2 % of its peak from the bone truth on 10 realistic-artefact clips, 7.6 % at
  // 8 Hz: docs/kinematics.md "Cut-off at low frame rates"). With low_rate_band_rule (default)
  // every coordinate is then filtered at MaxCutoffHz (8 Hz at 25 and 30 Hz) and the result says
  // so (KinematicsResult::cutoff_rule); false: residual analysis regardless. From
  // 2 x max_cutoff_hz / tail_start_fraction = 32 Hz up the rule does not apply.
  bool low_rate_band_rule = true;
  // True when the rule above applies at `sample_rate_hz` (cutoff_hz == 0, filtering on).
  bool ResidualAnalysisInapplicable(double sample_rate_hz) const;
  // false: the landmarks are exact (e.g. synth's bone truth) and are not filtered (no residual
  // analysis; force_filter.cutoff_hz = 0, so the dynamics leave the forces unfiltered too).
  bool filter_landmarks = true;
  // THE filter specification (design, padding, minimum run length) of every coordinate, of the
  // residual analysis and -- carried in KinematicsResult::force_filter -- of the forces in the
  // dynamics. Its cutoff_hz is replaced per coordinate (cutoff_hz above or residual analysis).
  ButterworthOptions filter;
  // Time column: if every t_i lies within uniform_time_tolerance * dt of the uniform grid
  // t_0 + i dt (dt = (t_last - t_0) / (n - 1)), the grid is used for filtering and derivatives
  // (e.g. Winter's times are rounded to ms); otherwise InputError (sampling must be uniform).
  double uniform_time_tolerance = 0.1;
  // Spline end conditions for derivatives (not_a_knot or natural; clamped has no end slopes to
  // give and is refused by Check()).
  SplineBoundary spline_boundary = SplineBoundary::kNotAKnot;
  // How velocities and accelerations of the (filtered, consistent) landmarks are computed
  // (kinematics/derivatives.h): the cubic spline's analytic derivatives (default), or Winter's
  // three-point central differences (for reproducing his Appendix A processing; the ends of each
  // run then come from the spline).
  DerivativeMethod derivatives = DerivativeMethod::kSpline;
  // Anthropometric fractions for segments the subject file does not define.
  AnthropometricTable anthropometry = AnthropometricTable::kWinter2009;
  // Walking direction: "auto" (from the trochanter's mean x velocity), "left_to_right",
  // "right_to_left".
  std::string walking_direction = "auto";
  // Kinematically consistent fit of the filtered markers: the paper's biomodel fit
  // (kinematics/consistent_fit.h) when all six near-side landmarks are present, else the fit of
  // the segments present (kinematics/chain_fit.h). consistent_fit = true (the default) APPLIES it: landmarks_m and
  // everything downstream (segments, angles, CM kinematics, events) come from the rigid model
  // (constant segment lengths, rigid foot triangle). On synth_default (rigid skeleton + a few mm
  // of skin artefact) the fitted joint angles are as close to the bone truth as the filtered
  // markers' (docs/kinematics_fit.md, kinematics/synth_truth_test.cpp). false: outputs are the
  // filtered markers; report_consistent_fit then still runs the fit and reports its lengths and
  // residual RMS in kinematics.json without applying it. Without the six landmarks the fit is not
  // run (reported in consistent_fit.note) and the outputs are the filtered markers.
  bool consistent_fit = true;
  bool report_consistent_fit = true;
  // The fit's own settings (marker sigma, per-landmark sigmas, robust loss, prior), for both the
  // six-landmark and the partial-chain fit. Default: the ARTEFACT-WEIGHTED fit, each landmark
  // weighted by its expected soft-tissue artefact (kSkinArtefactSigmaM): chosen against the bone
  // truth on 10 realistic-artefact synth clips tracked from video over no fit and the uniformly
  // weighted rigid fit (docs/kinematics.md "Defaults chosen on truth";
  // bench/skin_artefact_compare.cpp). ArtefactWeightedFitOptions() below; the uniform fit is
  // fit.landmark_sigma_m = {}.
  ConsistentFitOptions fit = ArtefactWeightedFitOptions();
  // Gait events from kinematics: vertical force threshold for events from forces, N.
  double force_threshold_n = 20.0;
  // Cycle normalisation: points per cycle (0..100 %).
  int cycle_points = 101;
  // Rigidity warnings (KinematicsResult::warnings): the fit's RMS marker residual above
  // warn_fit_residual_m, or a segment's marker-to-marker length varying (robust SD over frames
  // of the filtered markers) by more than warn_length_variation of its median length.
  double warn_fit_residual_m = 0.010;
  double warn_length_variation = 0.03;

  void Check() const;
};

// ------------------------------------------------------------------------------------------------
// Result

// One rigid segment of the model (kinematics/body_model.h's BodySegment). Angles use the axis of
// the header comment when its landmarks are present, else the segment's own proximal/distal line
// oriented as that axis (SegmentTopology::axis_distal_to_proximal; e.g. a foot given as
// malleolus -> metatarsal without a heel); axis_from / axis_to record which. The CM lies on the
// line proximal -> distal at com_from_proximal_m (negative = beyond the proximal end, 0 = at it),
// i.e. at the fraction com_from_proximal_m / length_m of the per-frame vector. length_m is the
// subject file's, else the median of the (fitted) data; source is "subject" or the table's name
// (per value if mixed, e.g. "subject(mass_kg,length_m)+winter2009").
using SegmentModel = BodySegment;

// Per-frame kinematics of one segment (same rows as KinematicsResult::time_s; NaN where the
// segment's landmarks are missing).
struct SegmentKinematics {
  std::vector<double> angle_rad;     // unwrapped (continuous) angle of the axis
  std::vector<double> omega_radps;   // d angle / dt
  std::vector<double> alpha_radps2;  // d^2 angle / dt^2
  std::vector<Eigen::Vector2d> com_m, com_v_mps, com_a_mps2;
};

struct CoordinateFilterInfo {
  std::string column;          // e.g. "heel_y_m"
  double cutoff_hz = 0.0;      // used
  double residual_cutoff_hz = 0.0;  // residual analysis' choice before clamping (0 if not run)
  bool clamped = false;        // residual analysis' choice was outside [min, max] or clamped
  ResidualAnalysisResult residual;  // empty when the cut-off was given
  int short_runs = 0;          // runs too short to filter (set to NaN)
};

struct GaitEvent {
  std::string type;    // "heel_strike" | "toe_off"
  std::string side;    // "near" | "far"
  std::string source;  // "kinematics" | "forces"
  double time_s = 0.0;
  long long frame = 0;  // nearest input frame
};

struct MissingSegment {
  std::string name;    // e.g. "hat"
  std::string reason;  // e.g. "landmark 'shoulder' not in the input"
};

struct KinematicsResult {
  std::vector<long long> frame;
  std::vector<double> time_s;           // the input's own times
  double sample_rate_hz = 0.0;
  std::string walking_direction;        // "left_to_right" | "right_to_left"
  // Walking frame, metres, filtered (and consistent when consistent_fitted); NaN where missing.
  LandmarkTable landmarks_m;
  bool consistent_fitted = false;       // the fit was applied to landmarks_m
  bool fit_ran = false;                 // the fit ran (applied or reported only)
  std::string consistent_fit_note;      // why not, or the fit summary
  double fit_residual_rms_m = 0.0;      // consistent fit: RMS marker residual, m (0 if not run)
  // Consistent fit's segment constants (hat_m, thigh_m, leg_m, heel_m, metatarsal_m, foot_m, m;
  // foot_angle_rad), when it ran.
  std::map<std::string, double> fitted_lengths_m;
  std::vector<CoordinateFilterInfo> filters;       // one per landmark coordinate present
  // How the cut-offs were chosen: "given" (cutoff_hz), "residual_analysis" (per coordinate,
  // clamped), "walking_band_top" (KinematicsOptions::low_rate_band_rule) or "none" (not
  // filtered); cutoff_rule_note says why in a sentence (kinematics.json "filter_rule").
  std::string cutoff_rule;
  std::string cutoff_rule_note;
  // Processing settings recorded in kinematics.json "processing": the filter design (the cut-off
  // is -3 dB of the double pass when true, of each pass when false), the end padding, the
  // derivative method and spline end condition.
  bool double_pass_correction = true;
  std::string pad_mode;
  std::string derivative_method;
  std::string spline_boundary;
  // The filter specification the dynamics applies to the forces ("filtered like the
  // kinematics"): KinematicsOptions::filter (same design: per-pass or corrected cut-off, padding)
  // at the median of the coordinates' cut-offs. kinematics.json "processing.force_filter".
  ButterworthOptions force_filter;
  // Markers far from rigid (KinematicsOptions::warn_*): one line each, e.g. "thigh length varies
  // 5.1 % (robust SD) over the clip: ..."; joint angles beyond their range (below). Also in
  // kinematics.json "warnings".
  std::vector<std::string> warnings;
  // Per joint angle with frames beyond what the joint can reach (kinematics.cpp kJointRangeDeg:
  // hip -50..140, knee -30..160, ankle -70..40 deg): how many frames; each is also a warning.
  std::map<std::string, int> joint_angles_outside_range;
  // How the time grid was made when the sample times were off a uniform grid by more than
  // KinematicsOptions::uniform_time_tolerance but less than half a step (a video sampled at a rate
  // that does not divide its own): "resampled onto a uniform grid ..."; empty otherwise. time_s
  // is then the grid. kinematics.json "time_grid".
  std::string time_grid_note;
  // Per segment: robust SD of the filtered markers' proximal-distal distance / its median.
  std::map<std::string, double> length_variation;
  // Segments computed, by name (BodyModel(model) is the immutable body model the dynamics walk).
  std::map<std::string, SegmentModel> model;
  std::map<std::string, SegmentKinematics> segments;  // same keys as model
  std::vector<MissingSegment> missing;             // segments not computed, with why
  // The rigid biomodel of the consistent fit (kinematics/biomodel.h): its Model::Describe() line
  // (e.g. "½HAT + near leg: 4 segments, ... (far leg not tracked)"), or why there is none; the
  // segments it has, and the paper's 7 segments it lacks with the reason (the far leg when only
  // the near leg is tracked).
  std::string biomodel;
  std::vector<std::string> biomodel_segments;
  std::vector<MissingSegment> biomodel_absent;
  // Joint angles (rad; NaN where a segment is missing), keys hip_flexion, knee_flexion,
  // ankle_dorsiflexion (far_* for the far leg).
  std::map<std::string, std::vector<double>> joint_angles_rad;
  std::vector<GaitEvent> events;
  // Cycle-normalised curves, one per near heel strike -> next near heel strike: percent 0..100
  // and per curve name (joint angles and segment angles, degrees).
  struct Cycle {
    double start_s = 0.0, end_s = 0.0;
    std::vector<double> percent;
    std::map<std::string, std::vector<double>> curves_deg;
  };
  std::vector<Cycle> cycles;
};

// Yu, Gabriel, Noble & An (1999, J Appl Biomech 15:318-329): the cut-off of a 2nd-order
// Butterworth that minimises the error of the SECOND derivative of gait data rises with the
// sample rate (their regression fc = 0.071 fs - 0.00003 fs^2, Hz), and residual analysis chooses
// below it, the more so the higher the rate. Used as the rate-dependent part of the upper clamp.
double RateOptimumCutoffHz(double sample_rate_hz);

// ------------------------------------------------------------------------------------------------
// Pipeline

// `input_m_lab`: landmarks in lab metres (unit "m"); `forces` (optional, lab frame, the forces.csv
// contract) only for gait events. InputError for bad input (unit, sampling, subject segments that
// name unknown landmarks); segments whose landmarks are absent are reported in `missing`.
KinematicsResult ComputeKinematics(const LandmarkTable& input_m_lab, const Subject& subject,
                                   const KinematicsOptions& options,
                                   const TimeSeries* forces = nullptr);

// ------------------------------------------------------------------------------------------------
// Input helpers

// A column map for landmark files with other marker names / units, e.g. Winter's Table A.1:
//   "ribcage=shoulder,hip=trochanter,knee=condyle,ankle=malleolus,met5=metatarsal"
// Columns <src>_x_<unit>, <src>_y_<unit> become <dst>_x_<unit'>, <dst>_y_<unit'>; units cm and mm
// are converted to m. Columns of unmapped, non-canonical markers (e.g. fibula, toe) are ignored.
struct ColumnMap {
  std::map<std::string, std::string> rename;  // source marker -> canonical landmark
  // Parses the spec above; InputError naming the entry for an unknown landmark or a bad entry.
  static ColumnMap Parse(const std::string& spec);
};

// Reads a landmark CSV (frame,time_s,<marker>_x_<unit>,...) applying `map` (empty = none).
// Units px, m, cm, mm. InputError naming the file otherwise.
LandmarkTable ReadLandmarksMapped(const std::filesystem::path& path, const ColumnMap& map);

// ------------------------------------------------------------------------------------------------
// Files (docs/kinematics.md): landmarks_m.csv, segments.csv, angles.csv, events.csv, cycles.csv,
// residuals.csv, kinematics.json.
void WriteKinematicsDir(const std::filesystem::path& dir, const KinematicsResult& result);
// Reads a directory written by WriteKinematicsDir back (model, landmarks, segments, angles,
// events, walking direction, force filter, warnings; residual curves and cycles are not read back). InputError naming the
// file for a missing or malformed file.
KinematicsResult ReadKinematicsDir(const std::filesystem::path& dir);

}  // namespace sagitta
