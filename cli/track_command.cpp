// `sagitta track VIDEO [--calib FILE] --out DIR`: landmarks_px.csv + track.json (+ overlays).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "calibration/camera_model.h"
#include "cli/commands.h"
#include "cli/marker_options.h"
#include "cli/output_policy.h"
#include "cli/progress_printer.h"
#include "core/body_checks.h"
#include "core/error.h"
#include "core/landmark_table.h"
#include "tracker/tracker.h"

namespace sagitta::cli {
namespace fs = std::filesystem;

void AddTrackCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand(
      "track", "detect, label and track the six landmarks of a side-view gait clip");
  struct Args {
    std::string video, out, calib, rate = "25", marker = "auto", hsv_low, hsv_high, labels, landmarks;
    double threshold = -1;  // not given
    int max_gap = 6;
    bool overlays = false, no_overlay_video = false, force = false, strict = false, quiet = false;
    bool json = false;
    int overlay_every = 1;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("VIDEO", a->video, "input video (any container/codec FFmpeg reads)")->required();
  cmd->add_option("--out", a->out, "output directory (landmarks_px.csv, track.json)")->required();
  cmd->add_option("--calib", a->calib, "calibration file; the video must have its image size");
  cmd->add_option("--rate", a->rate, "output rate in Hz, or 'native' (default 25)");
  cmd->add_option("--marker", a->marker,
                  "auto (default: adaptive levels learned from the clip; white or coloured decided "
                  "from the clip, reason in track.json), white (bright / retro-reflective; fixed "
                  "level 200 unless --threshold 0) or color (stands out by its chroma, or an HSV range)");
  cmd->add_option("--hsv-low", a->hsv_low,
                  "color markers: lower HSV bound H,S,V (OpenCV ranges; with --hsv-high, instead of "
                  "the adaptive chroma detection)");
  cmd->add_option("--hsv-high", a->hsv_high, "color markers: upper HSV bound H,S,V");
  cmd->add_option("--threshold", a->threshold,
                  "white markers: a fixed level 1..254 of min(B,G,R) a marker exceeds (default 200 "
                  "with --marker white; 0 = adaptive levels learned from the clip, the default "
                  "with --marker auto)");
  cmd->add_option("--labels", a->labels,
                  "CSV with one row (frame,time_s,<landmark>_x_px,<landmark>_y_px): approximate "
                  "positions in that frame, overriding automatic labelling");
  cmd->add_option("--landmarks", a->landmarks,
                  "the landmarks carrying a marker, comma-separated (default all six: shoulder,"
                  "trochanter,condyle,malleolus,heel,metatarsal), e.g. trochanter,condyle,malleolus,"
                  "metatarsal; landmarks_px.csv then has only their columns");
  cmd->add_option("--max-gap", a->max_gap, "fill gaps of up to N frames (default 6); longer stay lost");
  cmd->add_flag("--overlays", a->overlays, "write overlays to DIR/overlays (images, MP4, contact sheet)");
  cmd->add_option("--overlay-every", a->overlay_every, "with --overlays: an image every N frames (default 1, 0 = none)");
  cmd->add_flag("--no-overlay-video", a->no_overlay_video, "with --overlays: skip overlay.mp4");
  AddForceFlag(cmd, &a->force);
  cmd->add_flag("--quiet", a->quiet, "no progress on stderr (errors and warnings still)");
  cmd->add_flag("--json", a->json, "print a machine-readable summary (JSON) on stdout; no progress");
  cmd->add_flag("--strict", a->strict, "a video stream shorter than its container states is an error, not a warning");
  cmd->callback([a] {
    TrackOptions opt;
    if (a->rate == "native") {
      opt.sampling.native = true;
    } else {
      try {
        size_t used = 0;
        opt.sampling.rate_hz = std::stod(a->rate, &used);
        if (used != a->rate.size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw InputError(Cat("option rate = ", a->rate, ": must be a number in Hz or 'native'"));
      }
    }
    ApplyMarkerOptions(a->marker, a->hsv_low, a->hsv_high, a->threshold, &opt.detector);
    opt.sampling.strict = a->strict;
    if (!a->landmarks.empty()) opt.landmarks = ParseLandmarkSet(a->landmarks);
    opt.labels_csv = a->labels;
    if (!a->labels.empty()) {  // an upright walker: a swapped row is caught before tracking
      CheckBodyOrder(ReadLandmarkCsv(a->labels), true, a->labels, "a swapped --labels entry?");
    }
    opt.max_gap_frames = a->max_gap;
    if (!a->calib.empty()) {
      const CameraModel cam = ReadCalibrationFile(a->calib);
      opt.expected_image_size = cv::Size(cam.image_width, cam.image_height);
    }
    OverlayOptions ov;
    ov.every_n = a->overlay_every;
    ov.video = !a->no_overlay_video;
    opt.Check();
    ov.Check();
    StagedOutput out(a->out, {a->video, a->calib, a->labels}, TrackOutputPolicy(a->force));

    ProgressPrinter progress(a->quiet || a->json);
    opt.progress = progress.Callback();
    const TrackResult res = TrackVideo(a->video, opt);
    for (const std::string& w : TrackWarnings(res)) std::cerr << "sagitta: warning: " << w << "\n";
    WriteTrackOutputs(out.path(), res, opt);
    if (a->overlays) WriteOverlays(res, opt, ov, out.path() / "overlays");
    out.Commit();
    ReportForeignEntries(out);
    double tracked = 0;
    for (const LandmarkSummary& s : res.summary) tracked += s.tracked_fraction;
    const double tracked_percent = std::lround(1000 * tracked / LandmarkCount(res.landmarks)) / 10.0;
    if (a->json) {
      nlohmann::json j = {{"out", a->out},
                          {"landmarks_px", (fs::path(a->out) / "landmarks_px.csv").string()},
                          {"track_json", (fs::path(a->out) / "track.json").string()},
                          {"frames", res.frames.size()},
                          {"rate_hz", res.rate_hz},
                          {"walking_direction", res.right_to_left ? "right_to_left" : "left_to_right"},
                          {"passes", res.passes.size()},
                          {"landmarks", LandmarkSetText(res.landmarks)},
                          {"marker", MarkerKindName(res.marker)},
                          {"tracked_percent", tracked_percent},
                          {"verdict", TrackVerdictName(res.verdict)},
                          {"verdict_reasons", res.verdict_reasons},
                          {"warnings", TrackWarnings(res)},
                          {"camera_moved", res.camera.moved}};
      if (a->overlays) j["overlays"] = (fs::path(a->out) / "overlays").string();
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "tracked " << res.frames.size() << " frames at " << res.rate_hz << " Hz, "
              << (res.right_to_left ? "right_to_left" : "left_to_right") << ", " << tracked_percent
              << " % of the subject's marker-frames tracked, " << res.passes.size()
              << (res.passes.size() == 1 ? " pass" : " passes") << ", " << MarkerKindName(res.marker)
              << " markers, verdict " << TrackVerdictName(res.verdict) << "\n"
              << "  " << a->out << "/landmarks_px.csv\n  " << a->out << "/track.json\n";
    if (a->overlays) std::cout << "  " << a->out << "/overlays/\n";
  });
}

}  // namespace sagitta::cli
