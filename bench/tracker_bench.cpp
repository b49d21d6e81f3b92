// Tracker throughput against the decoding ceiling, measured side by side in one run:
//   - TrackVsDecode/<720|1080>/<crf>/<seconds>: each iteration decodes the clip alone (FrameSampler, every frame
//     to BGR) and then runs the whole tracker on it (decode + detect + label + track, overlays
//     off), timing both; counters: decode_fps, track_fps and their ratio (goal >= 0.85), and the
//     same ratio in process CPU time (cpu_ratio), which a loaded machine distorts less; minor
//     page faults per frame of each (allocation churn).
//   - Overlay/<720|1080>/20/4: the overlay pass (decode + draw + JPEG per frame + MP4); counter
//     overlay_ms_per_frame = (overlay pass - decode alone) / frames.
//   - OccludedDiscFitCost: one occluded-disc fit (tracker/occluded_disc.h) of a partly covered
//     marker.
// Clips: `sagitta synth` renders 4 s (and 10 s), 25 fps walking clips at 1280x720 and 1920x1080
// (CRF 20 and 14, see the BENCHMARK lines) once into $TMPDIR/sagitta_tracker_bench/ (SAGITTA_EXE is
// compiled in).
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <utility>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "core/process_memory.h"
#include "tracker/blob_detector.h"
#include "tracker/occluded_disc.h"
#include "tracker/test_clip.h"
#include "tracker/tracker.h"
#include "tracker/video_frames.h"

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path Clip(int height, int crf, int seconds = 4) {
  const char* tmp = std::getenv("TMPDIR");
  std::string name = std::to_string(height);
  if (crf != 20) name.append("_crf").append(std::to_string(crf));
  if (seconds != 4) name.append("_").append(std::to_string(seconds)).append("s");
  const fs::path dir = fs::path(tmp ? tmp : "/tmp") / "sagitta_tracker_bench" / name;
  const fs::path clip = dir / "clip.mp4";
  if (!fs::exists(clip)) {
    const int width = height * 16 / 9;
    const std::string cmd = std::string(SAGITTA_EXE) + " synth --no-calib --width " +
                            std::to_string(width) + " --height " + std::to_string(height) +
                            " --crf " + std::to_string(crf) + " --duration " + std::to_string(seconds) +
                            " --out " + dir.string() + " > /dev/null";
    if (std::system(cmd.c_str()) != 0 || !fs::exists(clip)) return {};
  }
  return clip;
}

// CPU seconds of the whole process (all decoder threads): on a loaded machine wall-clock ratios
// are distorted by how the scheduler shares the cores; CPU-time ratios much less.
double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Minor page faults of the process so far (first touches of fresh memory: ~10 us each here,
// ../shared/PERFORMANCE_NOTES.md), to tell allocation churn from compute.
long long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

double DecodeOnce(const fs::path& clip, long long* frames) {
  const auto t0 = Clock::now();
  sagitta::FrameSamplingOptions o;
  o.native = true;
  sagitta::FrameSampler s(clip, o);
  cv::Mat bgr;
  long long i;
  double t;
  *frames = 0;
  while (s.Next(bgr, &i, &t)) ++*frames;
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The clip of state.range(0) rows (rendered on first use) and tracking options for every frame;
// nullopt (the benchmark marked skipped) when the clip cannot be rendered.
std::optional<std::pair<fs::path, sagitta::TrackOptions>> Setup(benchmark::State& state) {
  const fs::path clip = Clip(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                             state.range(2) > 0 ? static_cast<int>(state.range(2)) : 4);
  if (clip.empty()) {
    state.SkipWithError("could not render the synth clip");
    return std::nullopt;
  }
  sagitta::TrackOptions opt;
  opt.sampling.native = true;
  return std::make_pair(clip, opt);
}

void TrackVsDecode(benchmark::State& state) {
  const auto setup = Setup(state);
  if (!setup) return;
  const auto& [clip, opt] = *setup;
  double decode_s = 0, track_s = 0, decode_cpu = 0, track_cpu = 0;
  long long frames = 0, decode_faults = 0, track_faults = 0;
  for (auto _ : state) {
    const long long f0 = MinorFaults();
    double c0 = ProcessCpuSeconds();
    decode_s += DecodeOnce(clip, &frames);
    double c1 = ProcessCpuSeconds();
    decode_cpu += c1 - c0;
    const long long f1 = MinorFaults();
    decode_faults += f1 - f0;
    const auto t0 = Clock::now();
    const sagitta::TrackResult r = sagitta::TrackVideo(clip, opt);
    benchmark::DoNotOptimize(r.frames.data());
    track_s += std::chrono::duration<double>(Clock::now() - t0).count();
    track_cpu += ProcessCpuSeconds() - c1;
    track_faults += MinorFaults() - f1;
  }
  const double n = static_cast<double>(state.iterations()) * frames;
  state.counters["decode_fps"] = n / decode_s;
  state.counters["track_fps"] = n / track_s;
  state.counters["ratio"] = decode_s / track_s;
  state.counters["cpu_ratio"] = decode_cpu / track_cpu;
  state.counters["decode_cpu_ms_per_frame"] = 1000 * decode_cpu / n;
  state.counters["track_cpu_ms_per_frame"] = 1000 * track_cpu / n;
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["decode_faults_per_frame"] = static_cast<double>(decode_faults) / n;
  state.counters["track_faults_per_frame"] = static_cast<double>(track_faults) / n;
}

void Overlay(benchmark::State& state) {
  const auto setup = Setup(state);
  if (!setup) return;
  const auto& [clip, opt] = *setup;
  const sagitta::TrackResult r = sagitta::TrackVideo(clip, opt);
  const fs::path out = clip.parent_path() / "overlays";
  double decode_s = 0, overlay_s = 0;
  long long frames = 0;
  for (auto _ : state) {
    decode_s += DecodeOnce(clip, &frames);
    const auto t0 = Clock::now();
    sagitta::WriteOverlays(r, opt, sagitta::OverlayOptions{}, out);
    overlay_s += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const double n = static_cast<double>(state.iterations()) * frames;
  state.counters["overlay_ms_per_frame"] = 1000 * (overlay_s - decode_s) / n;
  state.counters["decode_ms_per_frame"] = 1000 * decode_s / n;
}

}  // namespace

// Args: image height, x264 CRF of the synth clip. CRF 20 (synth's default) gives 0.7 / 1.4 Mb/s
// at 720p / 1080p, far below a camera's; CRF 14 gives 10.6 / 24 Mb/s, the bitrates of
// ../shared/PERFORMANCE_NOTES.md's decode ceilings (720p 8-12 Mb/s, 1080p 16-24 Mb/s). Decoding
// cost follows the bitrate, the tracker's does not, so the ratio is quoted for both.
BENCHMARK(TrackVsDecode)
    ->ArgsProduct({{720, 1080}, {20, 14}, {4}})
    ->Args({720, 20, 10})  // issue 10's speed bar is for clips of >= 10 s
    ->Args({1080, 20, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK(Overlay)->Args({720, 20, 4})->Args({1080, 20, 4})->Unit(benchmark::kMillisecond)->Iterations(2);
// One occluded-disc fit (tracker/occluded_disc.h: 9 Ceres solves from different starts) of a
// 6 px-radius marker 40 % covered by a vertical edge: what a partly covered marker costs.
void OccludedDiscFitCost(benchmark::State& state) {
  std::mt19937 rng(8);
  cv::Mat1f img = sagitta::testclip::Background({80, 80}, 2);
  sagitta::testclip::AddDisc(img, {40.3, 40.6}, 6.0, 230);
  cv::rectangle(img, cv::Rect(43, 0, 37, 80), 60, cv::FILLED);
  sagitta::BlobDetectorOptions opt;
  opt.threshold = 150;
  sagitta::BlobDetector det(opt);
  std::vector<sagitta::Blob> blobs;
  det.Detect(sagitta::testclip::ToFrame(img, 1.0, rng), cv::Rect(0, 0, 80, 80), &blobs);
  if (blobs.size() != 1) {
    state.SkipWithError("expected one blob");
    return;
  }
  for (auto _ : state) {
    const sagitta::OccludedDiscFit fit = sagitta::FitOccludedDisc(blobs[0], 6.0, cv::Rect(0, 0, 80, 80));
    benchmark::DoNotOptimize(fit);
  }
}
BENCHMARK(OccludedDiscFitCost)->Unit(benchmark::kMicrosecond);

// One whole-frame adaptive search (acquisition's per-frame cost, per look) on frame 50 of the
// clip: state.range(2) = 0 white (min of B, G, R), 1 colour (chroma). Counter blobs = found.
void WholeFrameDetect(benchmark::State& state) {
  const fs::path clip = Clip(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (clip.empty()) {
    state.SkipWithError("could not render the synth clip");
    return;
  }
  sagitta::FrameSamplingOptions so;
  so.native = true;
  sagitta::FrameSampler s(clip, so);
  cv::Mat bgr;
  long long i = 0;
  double t = 0;
  while (s.Next(bgr, &i, &t) && i < 50) {
  }
  sagitta::BlobDetectorOptions o;
  if (state.range(2) == 1) {
    o.marker = sagitta::MarkerKind::kColor;
    o.color_cue = sagitta::ColorCue::kChroma;
  }
  sagitta::BlobDetector det(o);
  const sagitta::TrackOptions defaults;  // the tracker's acquisition level
  const double level = std::max(defaults.min_level_floor, defaults.noise_snr * det.EstimateNoise(bgr));
  std::vector<sagitta::Blob> blobs;
  for (auto _ : state) {
    blobs.clear();
    det.Detect(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows), &blobs, level, /*split_large=*/true);
    benchmark::DoNotOptimize(blobs.data());
  }
  state.counters["blobs"] = static_cast<double>(blobs.size());
}
BENCHMARK(WholeFrameDetect)->Args({720, 20, 0})->Args({720, 20, 1})->Args({1080, 20, 0})->Unit(benchmark::kMillisecond);

// The CLI's process settings (cli/main.cpp), so the bench measures what `sagitta track` does.
int main(int argc, char** argv) {
  sagitta::KeepFrameBuffersAllocated();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
