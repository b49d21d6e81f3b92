#include "synth/camera_model.h"

#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta::synth {
namespace {
double Rad(double deg) { return deg * std::numbers::pi / 180.0; }

cv::Matx33d RotX(double a) {
  return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}
cv::Matx33d RotY(double a) {
  return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
}
cv::Matx33d RotZ(double a) {
  return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
}
}  // namespace

cv::Matx33d CameraModel::R() const {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

cv::Vec3d CameraModel::CentreLab() const { return -(R().t() * tvec); }

std::vector<cv::Point2d> CameraModel::Project(const std::vector<cv::Point3d>& lab) const {
  std::vector<cv::Point2d> px;
  if (lab.empty()) return px;
  cv::projectPoints(lab, rvec, tvec, camera_matrix, distortion, px);
  return px;
}

cv::Point2d CameraModel::Project(const cv::Point3d& lab) const {
  return Project(std::vector<cv::Point3d>{lab})[0];
}

double CameraModel::PixelsPerMetre(const cv::Point3d& lab) const {
  const double h = 0.01;
  const auto p = Project(std::vector<cv::Point3d>{lab - cv::Point3d(h, 0, 0), lab + cv::Point3d(h, 0, 0),
                                                 lab - cv::Point3d(0, h, 0), lab + cv::Point3d(0, h, 0)});
  return 0.5 * (cv::norm(p[1] - p[0]) + cv::norm(p[3] - p[2])) / (2.0 * h);
}

CameraModel MakeSynthCamera(int width, int height, const FramingOptions& framing) {
  SAGITTA_CHECK(width > 0 && height > 0);
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  const double f = height * 16.0 / 9.0;
  cam.camera_matrix = {f, 0, 0.504 * width - 0.5, 0, f, 0.494 * height - 0.5, 0, 0, 1};
  cam.distortion = {-0.25, 0.08, 0.0012, -0.0008, 0.0};
  // Base pose looks along lab -z with camera x = lab x, camera y = -lab y; then small rotations.
  const cv::Matx33d base(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d r = RotZ(Rad(framing.roll_deg)) * RotX(Rad(framing.pitch_deg)) *
                        RotY(Rad(framing.yaw_deg)) * base;
  const cv::Vec3d axis_lab = r.t() * cv::Vec3d(0, 0, 1);
  const cv::Vec3d target(framing.centre_x_m, framing.centre_y_m, 0.0);
  const cv::Vec3d centre = target - framing.distance_m * axis_lab;
  cv::Rodrigues(r, cam.rvec);
  cam.tvec = -(r * centre);
  return cam;
}

void WriteCameraYaml(const std::filesystem::path& path, const CameraModel& camera) {
  AtomicWriteWith(path, [&](const std::string& tmp) {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return false;
    fs << "image_width" << camera.width << "image_height" << camera.height;
    fs << "camera_matrix" << cv::Mat(camera.camera_matrix);
    fs << "distortion_coefficients" << cv::Mat(cv::Mat(camera.distortion).t());
    fs << "rvec" << cv::Mat(camera.rvec) << "tvec" << cv::Mat(camera.tvec);
    fs.release();
    return true;
  });
}

CameraModel ReadCameraYaml(const std::filesystem::path& path) {
  cv::FileStorage fs;
  try {
    fs.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    throw InputError(Cat(path.string(), ": not an OpenCV FileStorage file"));
  }
  if (!fs.isOpened()) throw InputError(Cat(path.string(), ": cannot open"));
  CameraModel cam;
  cv::Mat k, d, r, t;
  fs["image_width"] >> cam.width;
  fs["image_height"] >> cam.height;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  fs["rvec"] >> r;
  fs["tvec"] >> t;
  if (k.total() != 9 || d.total() != 5 || r.total() != 3 || t.total() != 3 || cam.width <= 0 ||
      cam.height <= 0) {
    throw InputError(Cat(path.string(), ": missing or malformed camera fields"));
  }
  k.convertTo(k, CV_64F);
  d.convertTo(d, CV_64F);
  r.convertTo(r, CV_64F);
  t.convertTo(t, CV_64F);
  cam.camera_matrix = cv::Matx33d(k.ptr<double>());
  cam.distortion = cv::Matx<double, 5, 1>(d.ptr<double>());
  cam.rvec = cv::Vec3d(r.ptr<double>());
  cam.tvec = cv::Vec3d(t.ptr<double>());
  return cam;
}

cv::Mat UndistortedRayMap(const CameraModel& camera) {
  // Newton's method on OpenCV's distortion model per pixel (converges to 1e-15 in a few steps;
  // cv::undistortPoints' fixed-point iteration needs many more at the barrel's corners).
  const double fx = camera.camera_matrix(0, 0), fy = camera.camera_matrix(1, 1);
  const double cx = camera.camera_matrix(0, 2), cy = camera.camera_matrix(1, 2);
  const double k1 = camera.distortion(0), k2 = camera.distortion(1), p1 = camera.distortion(2),
               p2 = camera.distortion(3), k3 = camera.distortion(4);
  cv::Mat rays(camera.height, camera.width, CV_64FC2);
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      cv::Vec2d* row = rays.ptr<cv::Vec2d>(v);
      const double yd = (v - cy) / fy;
      for (int u = 0; u < camera.width; ++u) {
        const double xd = (u - cx) / fx;
        double x = xd, y = yd;
        for (int it = 0; it < 20; ++it) {
          const double r2 = x * x + y * y;
          const double rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
          const double drad = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d rad / d r2
          const double ex = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd;
          const double ey = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd;
          const double a = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x;
          const double b = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;
          const double d = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x;
          const double det = a * d - b * b;
          const double dx = (d * ex - b * ey) / det, dy = (a * ey - b * ex) / det;
          x -= dx;
          y -= dy;
          if (std::abs(dx) + std::abs(dy) < 1e-15) break;
        }
        row[u] = cv::Vec2d(x, y);
      }
    }
  });
  return rays;
}

}  // namespace sagitta::synth
