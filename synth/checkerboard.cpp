#include "synth/checkerboard.h"

#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

cv::Matx33d Rot(double rx_deg, double ry_deg, double rz_deg) {
  const double a = rx_deg * kDeg, b = ry_deg * kDeg, c = rz_deg * kDeg;
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d ry(std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b));
  const cv::Matx33d rz(std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1);
  return rz * rx * ry;
}

}  // namespace

std::vector<cv::Point3d> BoardSpec::InnerCorners() const {
  std::vector<cv::Point3d> pts;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) pts.emplace_back(i * square_m, j * square_m, 0.0);
  return pts;
}

std::vector<cv::Point3d> BoardSpec::OuterCorners() const {
  const double m = (1.0 + margin_squares) * square_m;
  const double x0 = -m, x1 = (cols - 1) * square_m + m, y0 = -m, y1 = (rows - 1) * square_m + m;
  return {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
}

void RenderBoard(const CameraModel& camera, const cv::Mat& ray_map, const BoardSpec& board,
                 const cv::Matx33d& r, const cv::Vec3d& t, cv::Mat& img) {
  SAGITTA_CHECK(img.type() == CV_8UC3 && img.rows == camera.height && img.cols == camera.width);
  // Bounding box of the board in the image (outer corners and edge midpoints: distortion bows edges).
  std::vector<cv::Point3d> outline;
  const auto oc = board.OuterCorners();
  for (int e = 0; e < 4; ++e) {
    for (int k = 0; k < 16; ++k) outline.push_back(oc[e] + (oc[(e + 1) % 4] - oc[e]) * (k / 16.0));
  }
  std::vector<cv::Point2d> px;
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  cv::projectPoints(outline, rvec, t, camera.camera_matrix, camera.distortion, px);
  const cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>(px.begin(), px.end()));
  const cv::Rect roi = cv::Rect(int(std::floor(box.x)) - 3, int(std::floor(box.y)) - 3, int(box.width) + 8,
                                int(box.height) + 8) & cv::Rect(0, 0, camera.width, camera.height);
  if (roi.empty()) return;

  const cv::Vec3d n = r * cv::Vec3d(0, 0, 1);
  const double nt = n.dot(t);
  const cv::Matx33d rt = r.t();
  // Board coordinates of every pixel centre of the ROI plus a one-pixel rim (for the Jacobian).
  cv::Mat uv(roi.height + 2, roi.width + 2, CV_64FC2, cv::Scalar(NAN, NAN));
  for (int y = -1; y <= roi.height; ++y) {
    const int v = std::clamp(roi.y + y, 0, camera.height - 1);
    for (int x = -1; x <= roi.width; ++x) {
      const int u = std::clamp(roi.x + x, 0, camera.width - 1);
      const cv::Vec2d ray = ray_map.at<cv::Vec2d>(v, u);
      const cv::Vec3d d(ray[0], ray[1], 1.0);
      const double den = n.dot(d);
      if (std::abs(den) < 1e-12) continue;
      const double lambda = nt / den;
      if (lambda <= 0) continue;
      const cv::Vec3d q = rt * (lambda * d - t);
      // Clamped rim pixels would give a wrong Jacobian: extrapolate them instead below.
      uv.at<cv::Vec2d>(y + 1, x + 1) = cv::Vec2d(q[0], q[1]);
    }
  }
  const double s = board.square_m;
  const double m = (1.0 + board.margin_squares) * s;
  const double bx0 = -m, bx1 = (board.cols - 1) * s + m, by0 = -m, by1 = (board.rows - 1) * s + m;
  const double cx0 = -s, cx1 = board.cols * s, cy0 = -s, cy1 = board.rows * s;
  constexpr double kBlack = 30.0, kWhite = 228.0;
  constexpr int kSub = 4;
  for (int y = 0; y < roi.height; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(roi.y + y);
    for (int x = 0; x < roi.width; ++x) {
      const cv::Vec2d c = uv.at<cv::Vec2d>(y + 1, x + 1);
      if (std::isnan(c[0])) continue;
      // Local Jacobian d(board)/d(pixel) from central differences (one-sided at the image rim).
      auto at = [&](int yy, int xx) { return uv.at<cv::Vec2d>(yy + 1, xx + 1); };
      const bool lx = roi.x + x - 1 >= 0, rx = roi.x + x + 1 < camera.width;
      const bool ty = roi.y + y - 1 >= 0, by = roi.y + y + 1 < camera.height;
      cv::Vec2d ju = ((rx ? at(y, x + 1) : c) - (lx ? at(y, x - 1) : c)) * (1.0 / ((rx ? 1 : 0) + (lx ? 1 : 0)));
      cv::Vec2d jv = ((by ? at(y + 1, x) : c) - (ty ? at(y - 1, x) : c)) * (1.0 / ((by ? 1 : 0) + (ty ? 1 : 0)));
      if (std::isnan(ju[0]) || std::isnan(jv[0])) continue;
      double board_sum = 0.0;
      int on_board = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        const double oy = (sy + 0.5) / kSub - 0.5;
        for (int sx = 0; sx < kSub; ++sx) {
          const double ox = (sx + 0.5) / kSub - 0.5;
          const double bu = c[0] + ju[0] * ox + jv[0] * oy, bv = c[1] + ju[1] * ox + jv[1] * oy;
          if (bu < bx0 || bu > bx1 || bv < by0 || bv > by1) continue;
          ++on_board;
          double val = kWhite;
          if (bu >= cx0 && bu < cx1 && bv >= cy0 && bv < cy1) {
            const long a = long(std::floor(bu / s)) + long(std::floor(bv / s));
            if (a % 2 == 0) val = kBlack;
          }
          board_sum += val;
        }
      }
      if (on_board == 0) continue;
      const double w = double(on_board) / (kSub * kSub);
      const double val = board_sum / on_board;
      cv::Vec3b& p = row[roi.x + x];
      for (int ch = 0; ch < 3; ++ch) p[ch] = cv::saturate_cast<uchar>(p[ch] * (1.0 - w) + val * w);
    }
  }
}

std::vector<BoardPose> CalibrationViewPoses(const CameraModel& camera, const cv::Mat& ray_map,
                                            const BoardSpec& board) {
  struct Spec {
    double u, v, z, rx, ry, rz;  // target image position of the board centre (fractions), depth, tilts
  };
  const std::vector<Spec> specs = {
      {0.50, 0.50, 0.95, 0, 0, 0},       {0.16, 0.18, 1.00, 20, -25, 5},  {0.84, 0.18, 1.00, 20, 25, -5},
      {0.16, 0.82, 1.00, -20, -25, -5},  {0.84, 0.82, 1.00, -20, 25, 5},  {0.50, 0.14, 1.10, 30, 0, 0},
      {0.50, 0.86, 1.10, -30, 0, 0},     {0.10, 0.50, 1.10, 0, -35, 0},   {0.90, 0.50, 1.10, 0, 35, 0},
      {0.35, 0.35, 0.80, 10, 15, 10},    {0.65, 0.65, 0.80, -10, -15, -10}, {0.30, 0.70, 1.30, 25, 20, 15},
      {0.70, 0.30, 1.30, -25, -20, -15}, {0.50, 0.50, 1.40, 35, 10, 30},  {0.25, 0.50, 0.75, -15, 30, -20},
  };
  const cv::Point3d centre_board(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  // The rendered image must hold the whole board (paper) with a margin.
  std::vector<cv::Point3d> outline;
  const auto oc = board.OuterCorners();
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < 8; ++k) outline.push_back(oc[e] + (oc[(e + 1) % 4] - oc[e]) * (k / 8.0));
  std::vector<BoardPose> poses;
  for (const auto& sp : specs) {
    const cv::Matx33d r = Rot(sp.rx, sp.ry, sp.rz);
    double u = sp.u, v = sp.v, z = sp.z;
    BoardPose pose{r, {}};
    for (int iter = 0; iter < 200; ++iter) {
      const int pu = std::clamp(int(std::lround(u * camera.width)), 0, camera.width - 1);
      const int pv = std::clamp(int(std::lround(v * camera.height)), 0, camera.height - 1);
      const cv::Vec2d ray = ray_map.at<cv::Vec2d>(pv, pu);
      const cv::Vec3d centre_cam = z * cv::Vec3d(ray[0], ray[1], 1.0);
      pose.t = centre_cam - r * cv::Vec3d(centre_board.x, centre_board.y, 0);
      std::vector<cv::Point2d> px;
      cv::Vec3d rvec;
      cv::Rodrigues(r, rvec);
      cv::projectPoints(outline, rvec, pose.t, camera.camera_matrix, camera.distortion, px);
      bool inside = true;
      for (const auto& p : px) {
        if (p.x < 6 || p.y < 6 || p.x > camera.width - 7 || p.y > camera.height - 7) inside = false;
      }
      if (inside) break;
      // Pull the board toward the image centre and a little further away until it fits.
      u = 0.5 + 0.97 * (u - 0.5);
      v = 0.5 + 0.97 * (v - 0.5);
      z *= 1.01;
    }
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace sagitta::synth
