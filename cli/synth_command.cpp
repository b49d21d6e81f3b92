// `sagitta synth --out DIR [options]`: renders a synthetic walking dataset with ground truth.
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "cli/output_policy.h"
#include "core/error.h"
#include "core/landmark_table.h"
#include "core/subject.h"
#include "dynamics/forces.h"
#include "dynamics/truth_loads.h"
#include "synth/random_scene.h"
#include "synth/synth.h"
#include "tracker/tracker.h"

namespace sagitta::cli {
namespace {

std::array<int, 3> ParseRgb(const std::string& s) {
  std::array<int, 3> rgb{};
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> rgb[0] >> c1 >> rgb[1] >> c2 >> rgb[2]) || c1 != ',' || c2 != ',' || !in.eof()) {
    throw InputError("option marker-color = " + s + ": must be R,G,B (e.g. 40,210,60)");
  }
  return rgb;
}

}  // namespace

void AddSynthCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand(
      "synth", "Render a synthetic side-view walking clip with ground truth (docs/synth.md)");
  struct Args {
    std::string out;
    synth::SynthOptions options;
    std::string marker_color, landmarks;
    bool extra_markers = false;
    bool no_occlusion = false;
    bool occlusion = false;
    std::uint64_t random_scene = 0;
    bool print_scene = false;
    synth::RandomSceneLimits limits;
    bool force = false;
  };
  auto args = std::make_shared<Args>();
  auto& o = args->options;
  cmd->add_option("--out", args->out, "Output directory (created)")->required();
  cmd->add_option("--width", o.width, "Image width, px")->capture_default_str();
  cmd->add_option("--height", o.height, "Image height, px")->capture_default_str();
  cmd->add_option("--fps", o.fps, "Frame rate: 25, 30, 50 or 60")->capture_default_str();
  cmd->add_option("--duration", o.duration_s, "Clip length, s")->capture_default_str();
  cmd->add_option("--direction", o.direction, "Walking direction in the image: ltr or rtl")->capture_default_str();
  cmd->add_option("--marker", o.marker, "Marker look: white or color")->capture_default_str();
  cmd->add_option("--marker-color", args->marker_color, "Marker colour R,G,B for --marker color (default 40,210,60)");
  cmd->add_option("--marker-size-mm", o.marker_size_mm, "Marker diameter, mm")->capture_default_str();
  cmd->add_option("--marker-size-px", o.marker_size_px,
                  "Marker diameter in px at the walking plane centre (overrides --marker-size-mm)");
  cmd->add_option("--noise", o.noise, "Sensor noise sigma, grey levels")->capture_default_str();
  cmd->add_flag("--occlusion", args->occlusion, "Near arm in front of the body (default)");
  cmd->add_flag("--no-occlusion", args->no_occlusion, "Near arm drawn behind the body: no marker occlusion");
  cmd->add_option("--seed", o.seed, "Random seed (texture, noise, start phase)")->capture_default_str();
  cmd->add_option("--exposure", o.exposure_s, "Shutter time for motion blur, s")->capture_default_str();
  cmd->add_option("--marker-blur-px", o.marker_blur_px, "Optical blur sigma at the markers, px")->capture_default_str();
  cmd->add_option("--crf", o.crf, "x264 constant rate factor")->capture_default_str();
  cmd->add_option("--pan-px-per-s", o.pan_px_per_s,
                  "Camera turning to follow the walker: the image moves by this many px/s (0 = fixed camera)")
      ->capture_default_str();
  cmd->add_option("--skin-artefact", o.skin_artefact,
                  "Soft-tissue artefact of the skin markers: small (a few mm), realistic (7-20 mm "
                  "peak-to-peak, as on people) or none")
      ->capture_default_str();
  cmd->add_option("--plate-force", o.plate_force,
                  "Force plate: motion_band (Winter's stance in the motion's Fourier band, consistent with it) or "
                  "as_measured (Winter's samples, heel-strike transient included)")
      ->capture_default_str();
  cmd->add_flag("!--no-calib", o.calibration_images, "Skip the calibration images (calib/)");
  cmd->add_option("--landmarks", args->landmarks,
                  "The landmarks carrying a marker, comma-separated (default all six); truth_px.csv has "
                  "only their columns");
  cmd->add_flag("--extra-markers", args->extra_markers,
                "Three more markers on the body (pelvis ASIS, mid-thigh, mid-shank), not in any truth file");
  auto* random = cmd->add_option("--random-scene", args->random_scene,
                                 "Draw every filming condition from this seed (domain randomisation, docs/synth.md "
                                 "\"Random scenes\"); only --out, --max-lead-in, --max-duration, --max-walk, --max-height combine");
  cmd->add_option("--max-lead-in", args->limits.max_lead_in_s, "--random-scene: cap on the lead-in, s")
      ->capture_default_str();
  cmd->add_option("--max-duration", args->limits.max_duration_s, "--random-scene: cut the clip at this length, s")
      ->capture_default_str();
  cmd->add_option("--max-walk", args->limits.max_walk_s,
                  "--random-scene: cut the clip at this long after the lead-in, s")
      ->capture_default_str();
  cmd->add_option("--max-height", args->limits.max_height_px,
                  "--random-scene: draw no resolution taller than this (the next smaller one instead), px")
      ->capture_default_str();
  cmd->add_flag("--print-scene", args->print_scene,
                "--random-scene: print the drawn conditions (JSON) and exit without rendering");
  AddForceFlag(cmd, &args->force);
  cmd->callback([args, cmd, random] {
    auto& opt = args->options;
    if (random->count() > 0) {
      for (const char* other : {"--width", "--height", "--fps", "--duration", "--direction", "--marker", "--marker-color",
                                "--marker-size-mm", "--marker-size-px", "--noise", "--occlusion", "--no-occlusion",
                                "--seed", "--exposure", "--marker-blur-px", "--crf", "--skin-artefact", "--no-calib"}) {
        if (cmd->count(other) > 0) {
          throw InputError(Cat("option ", other, ": cannot be combined with --random-scene (the scene draws it)"));
        }
      }
      if (args->random_scene == 0) throw InputError("option random-scene = 0: must be >= 1");
      opt = synth::RandomSceneOptions(args->random_scene, args->limits);
      if (args->print_scene) {
        std::cout << opt.scene.dump() << "\n";
        return;
      }
    } else {
      if (args->print_scene) throw InputError("option --print-scene: only with --random-scene");
      if (cmd->count("--max-lead-in") + cmd->count("--max-duration") + cmd->count("--max-walk") +
              cmd->count("--max-height") > 0) {
        throw InputError("options --max-lead-in, --max-duration, --max-walk, --max-height: only with --random-scene");
      }
      if (args->occlusion && args->no_occlusion) {
        throw InputError("options --occlusion and --no-occlusion: give at most one");
      }
      opt.occlusion = !args->no_occlusion;
      if (!args->marker_color.empty()) opt.marker_rgb = ParseRgb(args->marker_color);
    }
    // A marker subset and extras on a random scene too (the scene draws neither).
    if (!args->landmarks.empty()) opt.landmarks = ParseLandmarkSet(args->landmarks, "--landmarks", false);
    opt.extra_markers = args->extra_markers;
    opt.Check();
    StagedOutput out(args->out, {}, SynthOutputPolicy(args->force));
    const synth::SynthSummary s = synth::SynthesizeDataset(opt, out.path());
    // Joint-load truth from the rigid skeleton (synth cannot call dynamics: layers). Random scenes
    // re-time Winter's forces without matching the scaled walk, so they get no load truth.
    if (args->random_scene == 0) {
      const std::filesystem::path d = out.path();
      dynamics::WriteJointLoadsCsv(d / "truth_loads.csv",
                                   dynamics::ComputeTruthLoads(ReadLandmarkCsv(d / "truth_bone_m.csv"),
                                                               dynamics::ReadForcesCsv(d / "forces.csv"),
                                                               ReadSubjectYaml(d / "subject.yml")),
                                   {});
    }
    out.Commit();
    ReportForeignEntries(out);
    std::cout << "synth: " << s.frames << " frames (" << opt.width << "x" << opt.height << ", " << opt.fps
              << " fps, " << s.metadata["walking_direction"].get<std::string>() << ") in " << args->out
              << "/ (clip.mp4 " << s.clip_bytes / 1024 << " KiB, rendered in " << s.render_s << " s)\n";
  });
}

}  // namespace sagitta::cli
