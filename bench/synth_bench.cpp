// Cost of `sagitta synth`: one rendered frame (720p, 1080p) and the whole default dataset
// (clip + calibration images). CI renders several clips, so the default dataset must stay well
// under 60 s on one core (target < 20 s).
#include <filesystem>

#include <benchmark/benchmark.h>

#include "synth/synth.h"

namespace {

void BM_RenderFrame(benchmark::State& state) {
  sagitta::synth::SynthOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  const sagitta::synth::SynthScene scene(o);
  cv::Mat img;
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scene.RenderFrame(f, img));
    f = (f + 1) % scene.frames();
  }
}
BENCHMARK(BM_RenderFrame)->Args({1280, 720})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

void BM_SceneSetup(benchmark::State& state) {  // camera ray map + background
  for (auto _ : state) benchmark::DoNotOptimize(sagitta::synth::SynthScene(sagitta::synth::SynthOptions{}).frames());
}
BENCHMARK(BM_SceneSetup)->Unit(benchmark::kMillisecond);

void BM_DefaultDataset(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "sagitta_synth_bench";
  for (auto _ : state) benchmark::DoNotOptimize(sagitta::synth::SynthesizeDataset({}, dir).frames);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DefaultDataset)->Iterations(2)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
