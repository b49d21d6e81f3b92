// Ceres consistent fit (kinematics/consistent_fit.h) on synthetic walking at 25 Hz: issue 5's bar
// is < 50 ms for a 10 s clip (250 frames) on 2 cores; also 2 s and 60 s clips for the growth with
// clip length, each linear solver, 1 vs 2 threads, the 7-segment model and the smoothness prior.
//   build-x/bench/consistent_fit_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "kinematics/consistent_fit.h"
#include "kinematics/newton_raphson_projection.h"
#include "kinematics/synthetic_gait_testing.h"

namespace sagitta {
namespace {

testing::SyntheticGait Clip(double seconds, bool far) {
  testing::SyntheticGaitOptions o;
  o.duration_s = seconds;
  return testing::MakeSyntheticGait(PaperTable1Geometry(), far, o);
}

// Args: clip seconds, linear solver, threads, far leg (0/1), prior sigma (rad/s^2, 0 = none).
void BM_FitConsistent(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  const bool far = state.range(3) != 0;
  const auto clip = Clip(seconds, far);
  ConsistentFitOptions o;
  o.linear_solver = static_cast<FitLinearSolver>(state.range(1));
  o.num_threads = static_cast<int>(state.range(2));
  o.smoothness_sigma_radps2 = static_cast<double>(state.range(4));
  const Model model(far, Geometry{});
  int iterations = 0;
  double ceres_s = 0.0, jac_s = 0.0, lin_s = 0.0;
  for (auto _ : state) {
    const ConsistentFitResult r =
        FitConsistent(model, clip.noisy_near, far ? &clip.noisy_far : nullptr, o);
    iterations = r.summary.iterations;
    ceres_s = r.summary.solve_time_s;
    jac_s = r.summary.jacobian_time_s;
    lin_s = r.summary.linear_solver_time_s;
    benchmark::DoNotOptimize(r.model.geometry().near.leg_m);
  }
  state.counters["frames"] = static_cast<double>(clip.noisy_near.rows());
  state.counters["lm_iterations"] = iterations;
  state.counters["ceres_ms"] = 1e3 * ceres_s;  // Ceres' own wall time of the last run
  state.counters["eval_ms"] = 1e3 * jac_s;     // of which residual + Jacobian evaluation
  state.counters["linsolve_ms"] = 1e3 * lin_s;  // of which linear solves
}

constexpr int kAuto = static_cast<int>(FitLinearSolver::kAuto);
constexpr int kDense = static_cast<int>(FitLinearSolver::kDenseSchur);
constexpr int kSparseSchur = static_cast<int>(FitLinearSolver::kSparseSchur);
constexpr int kIterative = static_cast<int>(FitLinearSolver::kIterativeSchur);
constexpr int kSparseCholesky = static_cast<int>(FitLinearSolver::kSparseNormalCholesky);

BENCHMARK(BM_FitConsistent)
    ->ArgNames({"seconds", "solver", "threads", "far", "prior"})
    // Growth with clip length, default options (DENSE_SCHUR, 1 thread, near leg).
    ->Args({2, kDense, 1, 0, 0})
    ->Args({10, kDense, 1, 0, 0})
    ->Args({60, kDense, 1, 0, 0})
    // The 10 s bar on 2 cores, and the other solvers.
    ->Args({10, kDense, 2, 0, 0})
    ->Args({10, kSparseSchur, 1, 0, 0})
    ->Args({10, kIterative, 1, 0, 0})
    ->Args({10, kSparseCholesky, 1, 0, 0})
    // The paper's 7 segments (9 DOF per frame).
    ->Args({10, kDense, 1, 1, 0})
    ->Args({10, kDense, 2, 1, 0})
    ->Args({10, kSparseSchur, 1, 1, 0})
    ->Args({10, kIterative, 1, 1, 0})
    ->Args({60, kDense, 1, 1, 0})
    // Smoothness prior (poses coupled across frames).
    ->Args({10, kAuto, 1, 0, 100})
    ->Args({10, kDense, 1, 0, 100})
    ->Args({10, kSparseSchur, 1, 0, 100})
    ->Args({10, kSparseCholesky, 1, 0, 100})
    ->Unit(benchmark::kMillisecond);

// The paper's baseline on the same 10 s clip.
void BM_NewtonRaphsonProjection(benchmark::State& state) {
  const auto clip = Clip(static_cast<double>(state.range(0)), false);
  const Model model(false, MedianGeometry(clip.noisy_near, nullptr));
  for (auto _ : state) {
    const ProjectionResult r = ProjectConstantLengths(model, clip.noisy_near, nullptr, {});
    benchmark::DoNotOptimize(r.landmarks.x[0].data());
  }
}
BENCHMARK(BM_NewtonRaphsonProjection)->Arg(10)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sagitta

BENCHMARK_MAIN();
