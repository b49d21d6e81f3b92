#include "tracker/occluded_disc.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include <ceres/ceres.h>

namespace sagitta {
namespace {

// Parameters: cx, cy, theta (edge normal, toward the uncovered side), d (distance of the centre
// inside the uncovered side), arm level, background, peak, the disc's blur scale and the occluder
// edge's (wider: motion blur and the video's half-resolution chroma).
constexpr int kNp = 9;
using Params = std::array<double, kNp>;
constexpr double kMinBlur = 0.2, kMaxBlur = 3.0;  // px
// Multi-start: each of the 9 starts kScreenIterations iterations, then the kRefinedStarts best
// up to kMaxIterations more.
constexpr int kScreenIterations = 4, kRefinedStarts = 3, kMaxIterations = 30;

double Logistic(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// The residuals value - model of all the pixels, with the analytic Jacobian (the logistic's
// derivative is S (1 - S)): one cost function for the whole patch (a residual block per pixel
// cost five times as much in Ceres' bookkeeping).
class DiscResiduals final : public ceres::CostFunction {
 public:
  DiscResiduals(const std::vector<cv::Point2d>& xy, const std::vector<double>& value, double radius)
      : xy_(xy), value_(value), radius_(radius) {
    set_num_residuals(static_cast<int>(xy.size()));
    mutable_parameter_block_sizes()->push_back(kNp);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* q = parameters[0];
    const double c = std::cos(q[2]), sn = std::sin(q[2]);
    const double sd = q[7], so = q[8];  // bounded to [kMinBlur, kMaxBlur]
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;  // row-major, n x kNp
    for (size_t i = 0; i < xy_.size(); ++i) {
      const double dx = xy_[i].x - q[0], dy = xy_[i].y - q[1];
      const double rho = std::max(std::sqrt(dx * dx + dy * dy), 1e-9);  // (std::hypot: 3x slower)
      const double zd = (radius_ - rho) / sd, zu = (c * dx + sn * dy + q[3]) / so;
      const double D = Logistic(zd), U = Logistic(zu);
      const double m = q[4] + (q[5] - q[4]) * U + (q[6] - q[5]) * U * D;
      residuals[i] = value_[i] - m;
      if (J == nullptr) continue;
      const double dMdU = (q[5] - q[4]) + (q[6] - q[5]) * D, dMdD = (q[6] - q[5]) * U;
      const double dD = D * (1 - D) / sd, dU = U * (1 - U) / so;
      double* row = J + i * kNp;  // d(residual) = -d(model)
      row[0] = -(dMdD * dD * dx / rho - dMdU * dU * c);
      row[1] = -(dMdD * dD * dy / rho - dMdU * dU * sn);
      row[2] = -(dMdU * dU * (-sn * dx + c * dy));
      row[3] = -(dMdU * dU);
      row[4] = -(1 - U);
      row[5] = -(U - U * D);
      row[6] = -(U * D);
      row[7] = dMdD * dD * zd;
      row[8] = dMdU * dU * zu;
    }
    return true;
  }

 private:
  const std::vector<cv::Point2d>& xy_;
  const std::vector<double>& value_;
  double radius_;
};

// The model's problem over one patch, solved from one start after another (the parameter block
// is the same storage: each Solve starts from what Start wrote into it).
class DiscProblem {
 public:
  DiscProblem(const std::vector<cv::Point2d>& xy, const std::vector<double>& value, double radius) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    problem_ = std::make_unique<ceres::Problem>(po);
    problem_->AddResidualBlock(new DiscResiduals(xy, value, radius), nullptr, q_.data());
    for (int k : {7, 8}) {
      problem_->SetParameterLowerBound(q_.data(), k, kMinBlur);
      problem_->SetParameterUpperBound(q_.data(), k, kMaxBlur);
    }
    options_.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 9 unknowns, a few hundred residuals
    options_.max_num_iterations = kMaxIterations;
    options_.function_tolerance = 1e-6;  // relative: the hand-written solver it replaced stopped there too
    options_.num_threads = 1;
    options_.logging_type = ceres::SILENT;
  }
  // Sum of squared residuals at the point reached from `start` within `max_iterations`; the
  // parameters in *q.
  double Minimise(const Params& start, int max_iterations, Params* q) {
    q_ = start;
    options_.max_num_iterations = max_iterations;
    ceres::Solver::Summary summary;
    ceres::Solve(options_, problem_.get(), &summary);
    *q = q_;
    return 2.0 * summary.final_cost;  // Ceres' cost is half the sum of squares
  }

 private:
  Params q_{};
  std::unique_ptr<ceres::Problem> problem_;
  ceres::Solver::Options options_;
};

}  // namespace

OccludedDiscFit FitOccludedDisc(const Blob& blob, double radius, cv::Rect image) {
  OccludedDiscFit out;
  out.center = blob.center;
  if (blob.patch.empty() || radius <= 0.5) return out;
  // The pixels within radius + 3 px of the blob's centroid (the disc's centre is within
  // ~radius / 2 of it while at least half of the disc shows).
  std::vector<cv::Point2d> xy;
  std::vector<double> value;
  const double reach = radius + 3.0;
  const cv::Mat& p = blob.patch;
  std::vector<uchar> all;
  for (int y = 0; y < p.rows; ++y)
    for (int x = 0; x < p.cols; ++x) {
      const cv::Point2d g(x + blob.patch_origin.x, y + blob.patch_origin.y);
      all.push_back(p.at<uchar>(y, x));
      if (std::hypot(g.x - blob.center.x, g.y - blob.center.y) > reach) continue;
      xy.push_back(g);
      value.push_back(p.at<uchar>(y, x));
    }
  if (xy.size() < 20) return out;
  std::nth_element(all.begin(), all.begin() + all.size() / 4, all.end());
  const double low = all[all.size() / 4];
  const double peak = *std::max_element(value.begin(), value.end());
  // Starts: no occluder, and an edge from each of 8 directions at a depth matching the area.
  const double ratio = std::clamp(blob.area_px / (CV_PI * radius * radius), 0.3, 1.0);
  DiscProblem problem(xy, value, radius);
  // Every start a few iterations, then the most promising ones to convergence (most starts lead
  // into the same basin or a clearly worse one: solving all nine fully cost twice as much).
  struct Trial {
    double cost;
    Params q;
  };
  std::vector<Trial> trials;
  for (int k = -1; k < 8; ++k) {
    const double th = k * CV_PI / 4;
    const double d0 = k < 0 ? 3 * radius : radius * (2 * ratio - 1);
    // The centroid of what is left lies on the uncovered side of the centre.
    const double back = k < 0 ? 0.0 : 0.4 * radius * (1 - ratio);
    const Params start = {blob.center.x - back * std::cos(th), blob.center.y - back * std::sin(th), th, d0,
                          low, low, peak, 0.6, 0.6};
    Trial t;
    t.cost = problem.Minimise(start, kScreenIterations, &t.q);
    trials.push_back(t);
  }
  std::stable_sort(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) { return a.cost < b.cost; });
  Params best{};
  double best_cost = 1e300;
  for (size_t k = 0; k < std::min<size_t>(kRefinedStarts, trials.size()); ++k) {
    Params q;
    const double c = problem.Minimise(trials[k].q, kMaxIterations, &q);
    if (c < best_cost) {
      best_cost = c;
      best = q;
    }
  }
  out.center = {best[0], best[1]};
  out.rms = std::sqrt(best_cost / xy.size());
  out.contrast = best[6] - best[5];
  // Covered fraction by sampling the disc: behind the edge or outside the image.
  const double nx = std::cos(best[2]), ny = std::sin(best[2]);
  int in = 0, covered = 0, outside_n = 0;
  constexpr int kGrid = 24;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      const double dx = radius * (2 * (i + 0.5) / kGrid - 1), dy = radius * (2 * (j + 0.5) / kGrid - 1);
      if (dx * dx + dy * dy > radius * radius) continue;
      ++in;
      const double gx = best[0] + dx, gy = best[1] + dy;
      const bool outside = gx < image.x - 0.5 || gy < image.y - 0.5 ||
                           gx > image.br().x - 0.5 || gy > image.br().y - 0.5;
      covered += outside || nx * dx + ny * dy + best[3] < 0;
      outside_n += outside;
    }
  out.covered = in ? static_cast<double>(covered) / in : 1.0;
  out.outside = in ? static_cast<double>(outside_n) / in : 1.0;
  out.ok = std::hypot(best[0] - blob.center.x, best[1] - blob.center.y) < radius && out.contrast > 0;
  return out;
}

}  // namespace sagitta
