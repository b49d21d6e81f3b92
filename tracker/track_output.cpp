// Files of `sagitta track`: landmarks_px.csv, track.json and the overlays to re-check them.
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "core/landmark_table.h"
#include "core/video_encoder.h"
#include "tracker/confidence.h"
#include "tracker/leg_tracker.h"
#include "tracker/tracker.h"

namespace sagitta {
namespace {

std::string FrameTag(const TrackedFrame& f) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "frame_%06lld_t%08.3fs", f.frame, f.time_s);
  return buf;
}

// `low`: TrackOptions::low_confidence, on the tracker's own score; reported confidences are
// calibrated (tracker/confidence.h), so the bar is mapped the same way.
cv::Scalar StatusColour(const TrackedPoint& p, double low) {
  if (p.status == MarkerStatus::kFilled) return {0, 220, 255};        // yellow
  if (p.status == MarkerStatus::kLost) return {0, 0, 255};            // red
  if (p.confidence < CalibratedConfidence(low)) return {0, 128, 255};  // orange
  return {0, 220, 0};                                                 // green
}

// Draws one frame's markers: stick figure, trails, crosses, labels, a caption.
void DrawOverlay(cv::Mat& img, const std::vector<TrackedFrame>& frames, size_t k,
                 const TrackOptions& opt, const OverlayOptions& ov) {
  const TrackedFrame& f = frames[k];
  const double scale = std::max(1.0, img.rows / 720.0);
  const int thick = std::max(1, static_cast<int>(std::lround(scale)));
  static constexpr std::array<std::array<int, 2>, 6> kStick = {
      {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {3, 5}, {4, 5}}};
  for (const auto& s : kStick) {
    const TrackedPoint &a = f.points[s[0]], &b = f.points[s[1]];
    if (a.status == MarkerStatus::kLost || b.status == MarkerStatus::kLost) continue;
    cv::line(img, a.p, b.p, {255, 200, 0}, thick, cv::LINE_AA);
  }
  for (int l = 0; l < kNumLandmarks; ++l) {
    const size_t from = k >= static_cast<size_t>(ov.trail_frames) ? k - ov.trail_frames : 0;
    for (size_t j = from; j < k; ++j) {
      const TrackedPoint &a = frames[j].points[l], &b = frames[j + 1].points[l];
      if (a.status == MarkerStatus::kLost || b.status == MarkerStatus::kLost) continue;
      cv::line(img, a.p, b.p, StatusColour(b, opt.low_confidence), 1, cv::LINE_AA);
    }
    const TrackedPoint& p = f.points[l];
    const std::string name(LandmarkName(kAllLandmarks[l]));
    if (p.status == MarkerStatus::kLost) continue;
    const cv::Scalar c = StatusColour(p, opt.low_confidence);
    const double r = 6 * scale;
    cv::line(img, p.p + cv::Point2d(-r, 0), p.p + cv::Point2d(r, 0), c, thick, cv::LINE_AA);
    cv::line(img, p.p + cv::Point2d(0, -r), p.p + cv::Point2d(0, r), c, thick, cv::LINE_AA);
    char txt[64];
    std::snprintf(txt, sizeof(txt), "%s %s %.2f", name.c_str(), MarkerStatusName(p.status),
                  p.confidence);
    cv::putText(img, txt, p.p + cv::Point2d(r + 3, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4 * scale, c,
                thick, cv::LINE_AA);
  }
  char cap[96];
  std::snprintf(cap, sizeof(cap), "frame %lld  t %.3f s", f.frame, f.time_s);
  cv::putText(img, cap, {10, static_cast<int>(24 * scale)}, cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale,
              {255, 255, 255}, thick, cv::LINE_AA);
}

// A flagged frame's tile: the body's bounding box with a margin, scaled to a fixed height.
cv::Mat Tile(const cv::Mat& img, const TrackedFrame& f, cv::Size tile) {
  cv::Rect2d box;
  bool any = false;
  for (const TrackedPoint& p : f.points) {
    if (p.status == MarkerStatus::kLost) continue;
    const cv::Rect2d r(p.p.x, p.p.y, 1, 1);
    box = any ? (box | r) : r;
    any = true;
  }
  cv::Rect roi(0, 0, img.cols, img.rows);
  if (any) {
    const double m = 0.25 * std::max(box.width, box.height) + 20;
    roi = cv::Rect(cvFloor(box.x - m), cvFloor(box.y - m), cvCeil(box.width + 2 * m),
                   cvCeil(box.height + 2 * m)) &
          roi;
  }
  cv::Mat out(tile, CV_8UC3, cv::Scalar(40, 40, 40));
  const double s = std::min(tile.width / static_cast<double>(roi.width),
                            (tile.height - 36) / static_cast<double>(roi.height));
  cv::Mat scaled;
  cv::resize(img(roi), scaled, cv::Size(), s, s, cv::INTER_AREA);
  scaled.copyTo(out(cv::Rect((tile.width - scaled.cols) / 2, 0, scaled.cols, scaled.rows)));
  std::string why;
  for (const std::string& r : f.flags) {
    if (r.rfind("lost:", 0) == 0 || r.rfind("labelled", 0) == 0) continue;
    if (!why.empty()) why += " ";
    why += r;
  }
  char cap[64];
  std::snprintf(cap, sizeof(cap), "frame %lld t %.3f s", f.frame, f.time_s);
  cv::putText(out, cap, {4, tile.height - 22}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1);
  cv::putText(out, why.substr(0, 60), {4, tile.height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.33,
              {0, 220, 255}, 1);
  return out;
}

// Frames shown on the contact sheet: filled, low confidence, near swaps, body-model rejections,
// partly hidden markers (a plain `lost` alone is reported in track.json only).
bool ForReview(const TrackedFrame& f) {
  for (const std::string& r : f.flags)
    if (r.rfind("lost:", 0) != 0 && r.rfind("labelled", 0) != 0 &&
        r.rfind("missing_source", 0) != 0)
      return true;
  return false;
}

}  // namespace

TimeSeries TrackTable(const TrackResult& res) {
  std::vector<double> time;
  std::vector<long long> frame;
  for (const TrackedFrame& f : res.frames) {
    time.push_back(f.time_s);
    frame.push_back(f.frame);
  }
  TimeSeries ts(time, frame);
  // Only the landmarks on the body (a --landmarks subset: its columns alone).
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    if (!res.landmarks[i]) continue;
    std::vector<double> x, y;
    for (const TrackedFrame& f : res.frames) {
      x.push_back(f.points[i].p.x);
      y.push_back(f.points[i].p.y);
    }
    ts.AddColumn(LandmarkColumnX(l, "px"), x);
    ts.AddColumn(LandmarkColumnY(l, "px"), y);
  }
  for (Landmark l : kAllLandmarks) {
    const int i = LandmarkIndex(l);
    if (!res.landmarks[i]) continue;
    std::vector<std::string> st;
    std::vector<double> c;
    for (const TrackedFrame& f : res.frames) {
      st.push_back(MarkerStatusName(f.points[i].status));
      c.push_back(std::round(f.points[i].confidence * 1000.0) / 1000.0);
    }
    ts.AddTextColumn(Cat(LandmarkName(l), "_status"), st);
    ts.AddColumn(Cat(LandmarkName(l), "_confidence"), c);
  }
  return ts;
}

void WriteTrackOutputs(const std::filesystem::path& dir, const TrackResult& res,
                       const TrackOptions& opt) {
  EnsureDirectory(dir);
  WriteTimeSeriesCsv(dir / "landmarks_px.csv", TrackTable(res));

  nlohmann::json j;
  j["video"] = res.video.string();
  j["frames"] = res.frames.size();
  j["rate_hz"] = res.rate_hz;
  j["rate"] = res.native_rate ? "native" : "resampled";
  j["image_width"] = res.video_info.width;
  j["image_height"] = res.video_info.height;
  j["video_nominal_fps"] = res.video_info.nominal_fps;
  j["walking_direction"] = res.right_to_left ? "right_to_left" : "left_to_right";
  j["walking_direction_evidence"] = res.direction_evidence;
  j["label_frame"] = res.label_frame;
  j["labels"] = res.labels_from_user ? "user" : "automatic";
  const FrameTimingStats& tm = res.timing;
  j["video_timing"] = {{"decoded_frames", tm.decoded},
                       {"selected_frames", tm.selected},
                       {"duplicated_frames", tm.duplicated},
                       {"dropped_frames", tm.dropped},
                       {"output_samples_without_frame", tm.missed_targets},
                       {"timestamps_repaired", tm.timestamps_repaired},
                       {"median_frame_interval_s", tm.median_dt_s},
                       {"min_frame_interval_s", tm.min_dt_s},
                       {"max_frame_interval_s", tm.max_dt_s},
                       {"variable_frame_rate", tm.variable_frame_rate},
                       {"nominal_frames", res.video_info.nominal_frames},
                       {"truncated", tm.truncated},
                       {"frames_short", tm.frames_short}};
  j["video_rotation_deg"] = res.video_info.rotation_deg;
  j["warnings"] = TrackWarnings(res);
  nlohmann::json statics = nlohmann::json::array();
  for (const cv::Point2d& p : res.static_blobs) statics.push_back({p.x, p.y});
  j["static_blobs_rejected_px"] = statics;
  static constexpr const char* kSegNames[] = {"shoulder-trochanter", "trochanter-condyle",
                                              "condyle-malleolus",   "malleolus-heel",
                                              "malleolus-metatarsal", "heel-metatarsal"};
  j["segment_length_px_at_labelling"] = nlohmann::json::object();
  for (int s = 0; s < 6; ++s)
    if (res.landmarks[kSegments[s][0]] && res.landmarks[kSegments[s][1]])
      j["segment_length_px_at_labelling"][kSegNames[s]] = res.segment_length_px[s];
  j["marker_radius_px"] = res.mean_marker_radius_px;
  j["full_frame_detections"] = res.full_frame_detections;
  j["unchanged_acquisition_frames"] = res.unchanged_acquisition_frames;
  j["unlabelled_frames_with_six_moving"] = res.unlabelled_frames_with_six_moving;
  j["camera"] = {{"moved", res.camera.moved},
                 {"max_shift_px", res.camera.max_shift_px},
                 {"final_shift_px", {res.camera.final_shift_px.x, res.camera.final_shift_px.y}},
                 {"frames_measured", res.camera.frames},
                 {"first_measured_time_s", res.camera.first_time_s},
                 {"last_measured_time_s", res.camera.last_time_s},
                 {"method", kCameraMotionMethod}};
  nlohmann::json set = nlohmann::json::array();
  for (Landmark l : kAllLandmarks)
    if (res.landmarks[LandmarkIndex(l)]) set.push_back(std::string(LandmarkName(l)));
  j["landmark_set"] = set;
  nlohmann::json not_found = nlohmann::json::array();
  for (Landmark l : kAllLandmarks)
    if (res.landmarks_not_found[LandmarkIndex(l)]) not_found.push_back(std::string(LandmarkName(l)));
  j["landmarks_not_found"] = not_found;
  j["landmarks"] = nlohmann::json::object();
  for (Landmark l : kAllLandmarks) {
    if (!res.landmarks[LandmarkIndex(l)]) continue;
    const LandmarkSummary& s = res.summary[LandmarkIndex(l)];
    j["landmarks"][std::string(LandmarkName(l))] = {
        {"tracked_percent", 100 * s.tracked_fraction},
        {"filled_percent", 100 * s.filled_fraction},
        {"lost_percent", 100 * s.lost_fraction},
        {"mean_confidence", s.mean_confidence}};
  }
  nlohmann::json flagged = nlohmann::json::array();
  for (const TrackedFrame& f : res.frames) {
    if (f.flags.empty()) continue;
    flagged.push_back({{"frame", f.frame}, {"time_s", f.time_s}, {"reasons", f.flags}});
  }
  j["flagged_frames"] = flagged;
  j["verdict"] = TrackVerdictName(res.verdict);
  j["verdict_reasons"] = res.verdict_reasons;
  j["marker"] = {{"look", res.marker == MarkerKind::kWhite
                              ? (res.retro_reflective ? "retro_reflective" : "white")
                              : "color"},
                 {"reason", res.marker_reason},
                 {"noise_sigma", res.noise_sigma},
                 {"detection_level", res.detection_level},
                 {"detection", res.detection_level > 0 ? "adaptive (top-hat over the local background)"
                                                      : "fixed threshold / HSV range"}};
  nlohmann::json passes = nlohmann::json::array();
  for (const TrackPass& p : res.passes) {
    nlohmann::json apart = nlohmann::json::object(), kept = nlohmann::json::object();
    for (int l = 0; l < kNumLandmarks; ++l)
      if (res.landmarks[l]) {
        apart[std::string(LandmarkName(kAllLandmarks[l]))] = p.both_ways.disagreed[l];
        kept[std::string(LandmarkName(kAllLandmarks[l]))] = p.both_ways.kept_forward[l];
      }
    nlohmann::json both = {{"checked", p.both_ways.checked},
                           {"note", p.both_ways.note},
                           {"compared_marker_frames", p.both_ways.compared},
                           {"disagreed_marker_frames", apart},
                           {"kept_forward_marker_frames", kept}};
    if (p.both_ways.checked) {
      both["label_frame"] = p.both_ways.label_frame;
      both["walking_direction"] = p.both_ways.right_to_left ? "right_to_left" : "left_to_right";
    }
    passes.push_back({{"first_frame", p.first_frame},
                      {"last_frame", p.last_frame},
                      {"first_time_s", p.first_time_s},
                      {"last_time_s", p.last_time_s},
                      {"label_frame", p.label_frame},
                      {"walking_direction", p.right_to_left ? "right_to_left" : "left_to_right"},
                      {"walking_direction_evidence", p.direction_evidence},
                      {"labels", p.labels_from_user ? "user" : "automatic"},
                      {"unlabelled_markers", p.unlabelled_markers},
                      {"both_ways", both},
                      {"trunk_swing", {{"judged", p.trunk_swing.judged},
                                       {"frames", p.trunk_swing.samples},
                                       {"span_s", p.trunk_swing.span_s},
                                       {"swing_deg", p.trunk_swing.trunk_swing_deg},
                                       {"implausible", p.trunk_swing.implausible}}}});
  }
  j["passes"] = passes;
  j["options"] = {{"rate", opt.sampling.native ? std::string("native") : Cat(opt.sampling.rate_hz)},
                  {"marker", MarkerKindName(opt.detector.marker)},
                  {"threshold", opt.detector.threshold},
                  {"max_gap_frames", opt.max_gap_frames},
                  {"landmarks", LandmarkSetText(opt.landmarks)},
                  {"labels_csv", opt.labels_csv.string()}};
  WriteJsonFile(dir / "track.json", j);
}

namespace {
std::string CameraMovedText(double max_shift_px) {
  return Cat("the camera moved during the clip (the background shifted up to ", std::lround(max_shift_px), " px)");
}
constexpr const char* kNeedsFixedCamera =
    " needs a fixed camera (film from a tripod; `sagitta track` still tracks the clip in image coordinates)";
}  // namespace

std::vector<std::string> TrackWarnings(const TrackResult& res) {
  std::vector<std::string> w;
  if (!res.timing.warning.empty()) w.push_back(res.timing.warning);
  if (res.landmarks_not_found[LandmarkIndex(Landmark::kShoulder)]) w.push_back(kShoulderNotFound);
  for (size_t p = 0; p < res.passes.size(); ++p)
    if (!res.passes[p].both_ways.checked)
      w.push_back(Cat("pass ", p + 1, " ", res.passes[p].both_ways.note,
                      ": its positions rest on one labelling and one tracking direction"));
  if (res.camera.moved)
    w.push_back(Cat(CameraMovedText(res.camera.max_shift_px), ": positions are in image coordinates; "
                    "a calibration of a fixed camera cannot map them to metres"));
  return w;
}

void CheckFixedCamera(const TrackResult& res, const std::string& what) {
  if (!res.camera.moved) return;
  throw InputError(Cat(res.video.string(), ": ", CameraMovedText(res.camera.max_shift_px), ": ", what, kNeedsFixedCamera));
}

void CheckFixedCameraOfTrackFile(const std::filesystem::path& landmarks_px, const std::string& what) {
  const std::filesystem::path tj = landmarks_px.parent_path() / "track.json";
  if (!std::filesystem::exists(tj)) return;
  nlohmann::json j;
  try {
    j = ReadJsonFile(tj);
  } catch (const std::exception&) {
    return;  // not ours to judge: the landmarks file is the input
  }
  const nlohmann::json* cam = j.contains("camera") ? &j["camera"] : nullptr;
  if (cam && cam->is_object() && cam->value("moved", false)) {
    throw InputError(Cat(tj.string(), ": camera.moved = true, ", CameraMovedText(cam->value("max_shift_px", 0.0)),
                         ": ", what, " for ", landmarks_px.string(), kNeedsFixedCamera));
  }
}

void OverlayOptions::Check() const {
  SAGITTA_CHECK_OPTION(every_n >= 0, "overlay_every", every_n, ">= 0");
  SAGITTA_CHECK_OPTION(trail_frames >= 0, "trail_frames", trail_frames, ">= 0");
  SAGITTA_CHECK_OPTION(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality", jpeg_quality,
                       "in 1..100");
}

void WriteOverlays(const TrackResult& res, const TrackOptions& opt, const OverlayOptions& ov,
                   const std::filesystem::path& dir) {
  ov.Check();
  EnsureDirectory(dir);
  FrameSampler sampler(res.video, opt.sampling);
  cv::Mat img;
  long long index = 0;
  double t = 0;
  size_t k = 0;
  std::optional<VideoEncoder> writer;
  cv::Size video_size;
  std::string video_tmp;
  const std::filesystem::path video_path = dir / "overlay.mp4";
  const cv::Size tile(320, 240);
  const int cols = 4, rows = 4;
  cv::Mat sheet;
  int tiles = 0, sheets = 0;
  auto flush_sheet = [&]() {
    if (tiles == 0) return;
    char name[32];
    std::snprintf(name, sizeof(name), "flagged_%02d.png", ++sheets);
    const cv::Mat s = sheet;
    AtomicWriteWith(dir / name, [&](const std::string& tmp) { return cv::imwrite(tmp, s); });
    tiles = 0;
  };
  FrameProgress progress(opt.progress, "overlays", sampler);
  try {
    while (sampler.Next(img, &index, &t)) {
      progress.Frame();
      // The overlay pass selects the same frames as the tracking pass (same sampler, same clip).
      while (k < res.frames.size() && res.frames[k].frame < index) ++k;
      if (k >= res.frames.size()) break;
      if (res.frames[k].frame != index) continue;
      DrawOverlay(img, res.frames, k, opt, ov);
      if (ov.every_n > 0 && k % static_cast<size_t>(ov.every_n) == 0) {
        const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, ov.jpeg_quality};
        AtomicWriteWith(dir / (FrameTag(res.frames[k]) + ".jpg"),
                        [&](const std::string& tmp) { return cv::imwrite(tmp, img, params); });
      }
      if (ov.video) {
        if (!writer) {
          video_tmp = (dir / ".overlay.tmp.mp4").string();
          video_size = img.size();
          VideoEncoderOptions enc;
          enc.width = img.cols;
          enc.height = img.rows;
          enc.fps = res.rate_hz > 0 ? res.rate_hz : 25.0;
          enc.crf = 23;  // a review video: x264's default quality
          enc.gop = std::max(1, static_cast<int>(std::lround(2 * enc.fps)));
          writer.emplace(video_tmp, enc);
        }
        SAGITTA_CHECK(img.type() == CV_8UC3 && img.size() == video_size, "overlay frames change size");
        writer->Write(img.ptr(), img.step);
      }
      if (ov.contact_sheet && ForReview(res.frames[k])) {
        if (tiles == 0) sheet = cv::Mat(tile.height * rows, tile.width * cols, CV_8UC3, cv::Scalar(0, 0, 0));
        Tile(img, res.frames[k], tile)
            .copyTo(sheet(cv::Rect((tiles % cols) * tile.width, (tiles / cols) * tile.height,
                                   tile.width, tile.height)));
        if (++tiles == cols * rows) flush_sheet();
      }
      ++k;
    }
    flush_sheet();
    if (writer) {
      writer->Finish();
      writer.reset();
      std::error_code ec;
      std::filesystem::rename(video_tmp, video_path, ec);
      if (ec) throw InputError(Cat("cannot write file ", video_path.string(), ": ", ec.message()));
    }
  } catch (...) {
    writer.reset();
    if (!video_tmp.empty()) {
      std::error_code ec;
      std::filesystem::remove(video_tmp, ec);
    }
    throw;
  }
}

}  // namespace sagitta
