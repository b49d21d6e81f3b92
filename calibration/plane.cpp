#include "calibration/plane.h"

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"

namespace sagitta {
namespace fs = std::filesystem;

PlaneMethod ParsePlaneMethod(std::string_view text) {
  if (text == "pose") return PlaneMethod::kPose;
  if (text == "homography") return PlaneMethod::kHomography;
  throw InputError(Cat("option --plane-method = ", text, ": must be pose or homography"));
}

const char* ToString(PlaneMethod m) { return m == PlaneMethod::kPose ? "pose" : "homography"; }

void PlaneBoardOptions::Check() const {
  SAGITTA_CHECK_OPTION(board.columns >= 2 && board.rows >= 2, "--plane-board", board.ToString(), ">= 2x2");
  SAGITTA_CHECK_OPTION(board.square_m > 0, "--plane-square", board.square_m, "> 0");
  SAGITTA_CHECK_OPTION(origin_m.allFinite(), "--origin", Cat(origin_m.x(), ",", origin_m.y()), "finite");
}

namespace {

Eigen::Matrix3d ToEigen(const cv::Matx33d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  }
  return e;
}

// Scales a homography so that its (2,2) entry is 1 when that is well defined: the stored
// matrix is then readable (translation in the last column) and deterministic.
Eigen::Matrix3d Normalised(const Eigen::Matrix3d& h) {
  return std::abs(h(2, 2)) > 1e-12 * h.norm() ? Eigen::Matrix3d(h / h(2, 2)) : Eigen::Matrix3d(h / h.norm());
}

void FillResiduals(const CameraModel& intrinsics, PlaneResult* r) {
  CameraModel m = intrinsics;
  m.has_plane = true;
  m.lab_from_undistorted_px = r->lab_from_undistorted_px;
  std::vector<Eigen::Vector2d> px;
  for (const cv::Point2f& p : r->corners_px) px.emplace_back(p.x, p.y);
  const std::vector<Eigen::Vector2d> lab = PixelToLab(m, px);
  const std::vector<Eigen::Vector2d> back = LabToPixel(m, r->corners_lab_m);
  double sum_m = 0, sum_px = 0;
  for (size_t i = 0; i < px.size(); ++i) {
    sum_m += (lab[i] - r->corners_lab_m[i]).squaredNorm();
    sum_px += (back[i] - px[i]).squaredNorm();
  }
  r->residual_rms_m = std::sqrt(sum_m / static_cast<double>(px.size()));
  r->residual_rms_px = std::sqrt(sum_px / static_cast<double>(px.size()));
  if (!std::isfinite(r->residual_rms_m) || !std::isfinite(r->residual_rms_px)) {
    throw ProcessingError("walking-plane fit is degenerate (reference points map to infinity)");
  }
}

}  // namespace

PlaneResult CalibratePlaneFromBoard(const CameraModel& intrinsics, const cv::Mat& grey,
                                    const std::string& image_name, const PlaneBoardOptions& options) {
  options.Check();
  SAGITTA_CHECK(grey.type() == CV_8UC1);
  if (grey.cols != intrinsics.image_width || grey.rows != intrinsics.image_height) {
    throw InputError(Cat(image_name, ": plane image is ", grey.cols, "x", grey.rows, " but the calibration views are ",
                         intrinsics.image_width, "x", intrinsics.image_height));
  }
  const BoardSpec& b = options.board;
  const BoardDetection det = DetectBoard(grey, b, options.detect);
  if (!det.found) {
    throw InputError(Cat(image_name, ": no ", b.ToString(), " board found in the plane image; check --plane-board "
                                     "(INNER corners) or use --plane-points"));
  }
  // Re-index the detected grid as seen in the image: i to the right, j down. OpenCV may start
  // at any corner, and the board may be held with either side horizontal.
  const auto at = [&](int r, int c) { return det.corners[r * b.columns + c]; };
  const cv::Point2f d_c = at(0, b.columns - 1) - at(0, 0);
  const cv::Point2f d_r = at(b.rows - 1, 0) - at(0, 0);
  const bool c_horizontal = std::abs(d_c.x) >= std::abs(d_c.y);
  const int nx = c_horizontal ? b.columns : b.rows;
  const int ny = c_horizontal ? b.rows : b.columns;
  const bool flip_c = c_horizontal ? d_c.x < 0 : d_c.y < 0;
  const bool flip_r = c_horizontal ? d_r.y < 0 : d_r.x < 0;
  PlaneResult result;
  result.edge_width_px = det.edge_width_px;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      int r = c_horizontal ? j : i;
      int c = c_horizontal ? i : j;
      if (flip_r) r = b.rows - 1 - r;
      if (flip_c) c = b.columns - 1 - c;
      result.corners_px.push_back(at(r, c));
      result.corners_lab_m.emplace_back(options.origin_m.x() + i * b.square_m, options.origin_m.y() - j * b.square_m);
    }
  }

  if (options.method == PlaneMethod::kPose) {
    // With the intrinsics known, the plane is a rigid pose (6 unknowns); a free homography has 8,
    // whose two extra (perspective) terms a small or steeply viewed board constrains poorly.
    result.method = "board_pose";
    std::vector<cv::Point3d> obj;
    for (const Eigen::Vector2d& p : result.corners_lab_m) obj.emplace_back(p.x(), p.y(), 0.0);
    std::vector<cv::Point2d> img(result.corners_px.begin(), result.corners_px.end());
    cv::Mat rvec, tvec;
    const cv::Mat k(intrinsics.camera_matrix);
    const cv::Mat d = intrinsics.distortion.empty() ? cv::Mat() : cv::Mat(intrinsics.distortion);
    bool ok = false;
    try {
      ok = cv::solvePnP(obj, img, k, d, rvec, tvec, false, cv::SOLVEPNP_IPPE);
      if (ok) cv::solvePnPRefineLM(obj, img, k, d, rvec, tvec);
    } catch (const cv::Exception& e) {
      throw ProcessingError(Cat(image_name, ": board pose estimation failed: ", e.err));
    }
    if (!ok) throw ProcessingError(Cat(image_name, ": board pose estimation failed"));
    cv::Matx33d rot;
    cv::Rodrigues(rvec, rot);
    const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    cv::Matx33d r1r2t;
    for (int i = 0; i < 3; ++i) {
      r1r2t(i, 0) = rot(i, 0);
      r1r2t(i, 1) = rot(i, 1);
      r1r2t(i, 2) = t[i];
    }
    const Eigen::Matrix3d undist_from_lab = ToEigen(intrinsics.camera_matrix * r1r2t);
    result.lab_from_undistorted_px = Normalised(undist_from_lab.inverse());
    result.view_angle_deg = std::acos(std::min(1.0, std::abs(rot(2, 2)))) * 180.0 / M_PI;
    const cv::Vec3d centre = -(rot.t() * t);
    result.distance_m = std::abs(centre[2]);
  } else {
    result.method = "board_homography";
    std::vector<Eigen::Vector2d> px;
    for (const cv::Point2f& p : result.corners_px) px.emplace_back(p.x, p.y);
    const std::vector<Eigen::Vector2d> undist = UndistortPixels(intrinsics, px);
    std::vector<cv::Point2d> src, dst;
    for (size_t i = 0; i < undist.size(); ++i) {
      src.emplace_back(undist[i].x(), undist[i].y());
      dst.emplace_back(result.corners_lab_m[i].x(), result.corners_lab_m[i].y());
    }
    const cv::Mat h = cv::findHomography(src, dst, 0);
    if (h.empty()) throw ProcessingError(Cat(image_name, ": homography estimation failed (degenerate corners)"));
    result.lab_from_undistorted_px = Normalised(ToEigen(cv::Matx33d(h)));
  }
  FillResiduals(intrinsics, &result);
  return result;
}

PlanePoints ReadPlanePointsFile(const fs::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw InputError(Cat(path.string(), ": cannot open plane-points file"));
  } catch (const YAML::Exception& e) {
    throw InputError(Cat(path.string(), ": invalid YAML at line ", e.mark.line + 1));
  }
  if (!root.IsMap()) throw InputError(Cat(path.string(), ": expected a YAML map with point_a_px, point_b_px, distance_m, ground_px"));
  const auto number = [&](const YAML::Node& n, const std::string& key) {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(Cat(path.string(), ": key '", key, "' is not a number"));
    }
    if (!std::isfinite(v)) throw InputError(Cat(path.string(), ": key '", key, "' is not finite"));
    return v;
  };
  const auto point = [&](const YAML::Node& n, const std::string& key) {
    if (!n || !n.IsSequence() || n.size() != 2) {
      throw InputError(Cat(path.string(), ": key '", key, "' is missing or not [u, v] (pixels)"));
    }
    return Eigen::Vector2d(number(n[0], key), number(n[1], key));
  };
  PlanePoints p;
  p.point_a_px = point(root["point_a_px"], "point_a_px");
  p.point_b_px = point(root["point_b_px"], "point_b_px");
  if (!root["distance_m"]) throw InputError(Cat(path.string(), ": key 'distance_m' is missing"));
  p.distance_m = number(root["distance_m"], "distance_m");
  if (!(p.distance_m > 0)) throw InputError(Cat(path.string(), ": key 'distance_m' = ", p.distance_m, ": must be > 0"));
  const YAML::Node g = root["ground_px"];
  if (!g || !g.IsSequence() || g.size() != 2) {
    throw InputError(Cat(path.string(), ": key 'ground_px' is missing or not [[u, v], [u, v]]"));
  }
  p.ground_a_px = point(g[0], "ground_px");
  p.ground_b_px = point(g[1], "ground_px");
  if (root["point_a_x_m"]) p.point_a_x_m = number(root["point_a_x_m"], "point_a_x_m");
  if ((p.point_a_px - p.point_b_px).norm() < 1.0) {
    throw InputError(Cat(path.string(), ": keys 'point_a_px' and 'point_b_px' are less than 1 px apart"));
  }
  if ((p.ground_a_px - p.ground_b_px).norm() < 1.0) {
    throw InputError(Cat(path.string(), ": key 'ground_px': the two points are less than 1 px apart"));
  }
  return p;
}

PlaneResult CalibratePlaneFromPoints(const CameraModel& intrinsics, const PlanePoints& points,
                                     const std::string& source) {
  const std::vector<Eigen::Vector2d> raw = {points.point_a_px, points.point_b_px, points.ground_a_px,
                                            points.ground_b_px};
  const std::vector<Eigen::Vector2d> u = UndistortPixels(intrinsics, raw);
  for (const auto& p : u) {
    if (!p.allFinite()) throw InputError(Cat(source, ": a point cannot be undistorted (outside the lens model)"));
  }
  const double ab = (u[1] - u[0]).norm();
  Eigen::Vector2d dir = (u[3] - u[2]).normalized();
  if (dir.x() < 0) dir = -dir;  // lab +x toward the image's right
  if (std::abs(dir.x()) < std::abs(dir.y())) {
    throw InputError(Cat(source, ": key 'ground_px' is steeper than 45 degrees; it must be the floor line"));
  }
  const Eigen::Vector2d up(dir.y(), -dir.x());  // image y points down, lab y up
  const double s = points.distance_m / ab;      // metres per undistorted pixel
  PlaneResult r;
  r.method = "two_points";
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h.row(0) << s * dir.x(), s * dir.y(), points.point_a_x_m - s * dir.dot(u[0]);
  h.row(1) << s * up.x(), s * up.y(), -s * up.dot(u[2]);
  r.lab_from_undistorted_px = h;
  for (const auto& p : raw) r.corners_px.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  for (const auto& p : u) r.corners_lab_m.push_back((h * p.homogeneous()).hnormalized());
  // Residuals are zero by construction here (no redundancy); FillResiduals only checks that the
  // mapping is finite at the reference points.
  FillResiduals(intrinsics, &r);
  return r;
}

}  // namespace sagitta
