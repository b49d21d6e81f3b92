#include "calibration/calibrate.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace fs = std::filesystem;

fs::path SummaryPathFor(const fs::path& calibration_file) {
  fs::path p = calibration_file;
  return p.replace_extension(".json");
}

fs::path CheckDirFor(const fs::path& calibration_file) {
  return calibration_file.parent_path() / (calibration_file.stem().string() + "_check");
}

void CalibrateOptions::Check() const {
  if (intrinsics_input.empty()) throw InputError("option --intrinsics: a folder of images or a video is required");
  if (out.empty()) throw InputError("option --out: the calibration file path is required");
  const std::string ext = out.extension().string();
  SAGITTA_CHECK_OPTION(ext == ".yml" || ext == ".yaml", "--out", out.string(), "a .yml or .yaml file");
  SAGITTA_CHECK_OPTION(plane_image.empty() || plane_points.empty(), "--plane-points", plane_points.string(),
                       "not combined with --plane (choose one)");
  intrinsics.Check();
  if (!plane_image.empty()) plane.Check();
}

namespace {

double Round(double v, double digits) {
  const double f = std::pow(10.0, digits);
  return std::round(v * f) / f;
}

cv::Mat ReadGreyImage(const fs::path& path, const char* option) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(Cat("option ", option, " = ", path.string(), ": no such file"));
  cv::Mat img;
  try {
    img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw InputError(Cat(path.string(), ": cannot decode image (corrupt or not an image)"));
  return img;
}

cv::Mat ToColour(const cv::Mat& grey) {
  cv::Mat c;
  cv::cvtColor(grey, c, cv::COLOR_GRAY2BGR);
  return c;
}

// The lab-frame 10 cm grid (1 m lines thicker, ground y = 0 and x = 0 highlighted), drawn through
// LabToPixel so that it bends with the lens exactly as the mapping does.
void DrawLabGrid(const CameraModel& model, cv::Mat* image) {
  std::vector<Eigen::Vector2d> border;
  const double w = model.image_width - 1.0, h = model.image_height - 1.0;
  for (int i = 0; i <= 40; ++i) {
    const double t = i / 40.0;
    border.emplace_back(t * w, 0.0);
    border.emplace_back(t * w, h);
    border.emplace_back(0.0, t * h);
    border.emplace_back(w, t * h);
  }
  const std::vector<Eigen::Vector2d> lab = PixelToLab(model, border);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& p : lab) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!(lo.x() < hi.x() && lo.y() < hi.y())) return;
  lo = lo.cwiseMax(Eigen::Vector2d(-20, -20));
  hi = hi.cwiseMin(Eigen::Vector2d(20, 20));
  const double step = (hi - lo).maxCoeff() > 12 ? 1.0 : 0.1;  // keep the picture readable
  const auto draw_line = [&](Eigen::Vector2d a, Eigen::Vector2d b, cv::Scalar colour, int thickness) {
    const int n = std::max(2, static_cast<int>((b - a).norm() / 0.01));
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i <= n; ++i) pts.push_back(a + (b - a) * (static_cast<double>(i) / n));
    const std::vector<Eigen::Vector2d> px = LabToPixel(model, pts);
    std::vector<cv::Point> poly;
    const auto flush = [&] {
      if (poly.size() >= 2) cv::polylines(*image, poly, false, colour, thickness, cv::LINE_AA);
      poly.clear();
    };
    for (const auto& p : px) {
      if (p.allFinite() && p.x() > -w && p.x() < 2 * w && p.y() > -h && p.y() < 2 * h) {
        poly.emplace_back(cvRound(p.x()), cvRound(p.y()));
      } else {
        flush();
      }
    }
    flush();
  };
  const auto style = [&](double v, bool axis_zero) {
    if (std::abs(v) < 1e-9) return std::make_pair(axis_zero ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 0, 0), 2);
    if (std::abs(v - std::round(v)) < 1e-9) return std::make_pair(cv::Scalar(0, 220, 255), 2);
    return std::make_pair(cv::Scalar(0, 200, 0), 1);
  };
  for (double x = std::ceil(lo.x() / step) * step; x <= hi.x() + 1e-9; x += step) {
    const double xr = Round(x, 6);
    const auto [c, t] = style(xr, false);
    draw_line({xr, lo.y()}, {xr, hi.y()}, c, t);
  }
  for (double y = std::ceil(lo.y() / step) * step; y <= hi.y() + 1e-9; y += step) {
    const double yr = Round(y, 6);
    const auto [c, t] = style(yr, true);  // ground y = 0 in red
    draw_line({lo.x(), yr}, {hi.x(), yr}, c, t);
  }
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  AtomicWriteWith(path, [&](const std::string& tmp) { return cv::imwrite(tmp, image); });
}

std::string SafeFileStem(const std::string& name) {
  std::string s = fs::path(name).stem().string();
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

void WriteCheckImages(const fs::path& dir, const CalibrateReport& report, const CalibrateOptions& options,
                      const cv::Mat& plane_grey) {
  for (const ViewRecord& v : report.intrinsics.views) {
    if (!v.detection.found || v.grey.empty()) continue;
    cv::Mat img = ToColour(v.grey);
    cv::drawChessboardCorners(img, options.intrinsics.board.PatternSize(), v.detection.corners, true);
    std::string label = Cat(v.name, ": ", ToString(v.status));
    if (v.rms_px >= 0) label += Cat(", rms ", Round(v.rms_px, 3), " px");
    const cv::Scalar colour = v.status == ViewStatus::kUsed ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255);
    cv::putText(img, label, {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.8, colour, 2, cv::LINE_AA);
    WritePng(dir / ("corners_" + SafeFileStem(v.name) + ".png"), img);
  }
  cv::Mat preview_src = plane_grey;
  if (preview_src.empty()) {
    for (const ViewRecord& v : report.intrinsics.views) {
      if (v.status == ViewStatus::kUsed && !v.grey.empty()) {
        preview_src = v.grey;
        break;
      }
    }
  }
  if (report.plane && !plane_grey.empty()) {
    cv::Mat img = ToColour(plane_grey);
    DrawLabGrid(report.model, &img);
    for (const cv::Point2f& p : report.plane->corners_px) cv::circle(img, p, 3, cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
    cv::putText(img, "lab grid 10 cm (1 m yellow, ground y=0 red, x=0 blue)", {10, 30}, cv::FONT_HERSHEY_SIMPLEX,
                0.7, cv::Scalar(0, 220, 255), 2, cv::LINE_AA);
    WritePng(dir / "plane_grid.png", img);
  }
  if (!preview_src.empty()) {
    cv::Mat undist;
    cv::undistort(preview_src, undist, cv::Mat(report.model.camera_matrix), cv::Mat(report.model.distortion));
    WritePng(dir / "undistorted.png", ToColour(undist));
  }
}

nlohmann::json MakeSummary(const CalibrateReport& r, const CalibrateOptions& o) {
  using nlohmann::json;
  const CameraModel& m = r.model;
  json views = json::array();
  json dropped = json::array();
  int used = 0;
  for (const ViewRecord& v : r.intrinsics.views) {
    json jv = {{"name", v.name}, {"status", ToString(v.status)}};
    jv["rms_px"] = v.rms_px >= 0 ? json(Round(v.rms_px, 4)) : json(nullptr);
    jv["edge_width_px"] = v.detection.found ? json(Round(v.detection.edge_width_px, 3)) : json(nullptr);
    views.push_back(jv);
    if (v.status == ViewStatus::kUsed) ++used;
    if (v.status == ViewStatus::kOutlier || v.status == ViewStatus::kBlurred) dropped.push_back(v.name);
  }
  json k = json::array();
  for (int i = 0; i < 3; ++i) k.push_back({m.camera_matrix(i, 0), m.camera_matrix(i, 1), m.camera_matrix(i, 2)});
  const std::vector<double>& sd = r.intrinsics.std_dev;
  json j = {
      {"calibration_file", r.calibration_file.filename().string()},
      {"intrinsics_input", o.intrinsics_input.string()},
      {"image_width", m.image_width},
      {"image_height", m.image_height},
      {"board", o.intrinsics.board.ToString()},
      {"square_m", o.intrinsics.board.square_m},
      {"detector", ToString(o.intrinsics.detect.detector)},
      {"distortion_model", ToString(o.intrinsics.model)},
      {"fix_aspect", o.intrinsics.fix_aspect},
      {"calibration_flags", r.intrinsics.calibration_flags},
      {"rms_px", Round(r.intrinsics.rms_px, 5)},
      {"camera_matrix", k},
      {"distortion_coefficients", m.distortion},
      {"std_dev", {{"fx_px", sd.size() > 0 ? sd[0] : 0}, {"fy_px", sd.size() > 1 ? sd[1] : 0},
                   {"cx_px", sd.size() > 2 ? sd[2] : 0}, {"cy_px", sd.size() > 3 ? sd[3] : 0},
                   {"k1", sd.size() > 4 ? sd[4] : 0}}},
      {"coverage", Round(r.intrinsics.coverage, 4)},
      {"min_coverage", o.intrinsics.min_coverage},
      {"views_total", r.intrinsics.views.size()},
      {"views_used", used},
      {"views", views},
      {"dropped_views", dropped},
      {"messages", r.intrinsics.messages},
      {"check_images", o.check_images ? json(r.check_dir.filename().string()) : json(nullptr)},
  };
  if (r.plane) {
    const PlaneResult& p = *r.plane;
    json jp = {{"method", p.method},
               {"residual_rms_px", Round(p.residual_rms_px, 4)},
               {"residual_rms_mm", Round(p.residual_rms_m * 1000.0, 4)},
               {"reference_points", p.corners_px.size()}};
    if (!o.plane_image.empty()) {
      jp["image"] = o.plane_image.string();
      jp["board"] = o.plane.board.ToString();
      jp["square_m"] = o.plane.board.square_m;
      jp["origin_m"] = {o.plane.origin_m.x(), o.plane.origin_m.y()};
      jp["edge_width_px"] = Round(p.edge_width_px, 3);
    } else {
      jp["points_file"] = o.plane_points.string();
      jp["note"] = "two points and a ground line: assumes the image plane parallel to the walking plane";
    }
    if (p.view_angle_deg >= 0) jp["view_angle_deg"] = Round(p.view_angle_deg, 3);
    if (p.distance_m >= 0) jp["camera_distance_m"] = Round(p.distance_m, 4);
    j["plane"] = jp;
  } else {
    j["plane"] = nullptr;
  }
  return j;
}

}  // namespace

CalibrateReport RunCalibrate(const CalibrateOptions& options) {
  options.Check();
  CalibrateReport report;
  report.calibration_file = options.out;
  report.summary_file = SummaryPathFor(options.out);
  report.check_dir = CheckDirFor(options.out);

  // 1. Intrinsics.
  std::error_code ec;
  std::vector<ViewRecord> views;
  if (fs::is_directory(options.intrinsics_input, ec)) {
    views = CollectFolderViews(options.intrinsics_input, options.intrinsics);
  } else if (fs::is_regular_file(options.intrinsics_input, ec)) {
    views = CollectVideoViews(options.intrinsics_input, options.intrinsics);
  } else {
    throw InputError(Cat("option --intrinsics = ", options.intrinsics_input.string(), ": no such folder or video file"));
  }
  report.intrinsics = CalibrateIntrinsics(std::move(views), options.intrinsics_input.string(), options.intrinsics);
  report.model = report.intrinsics.model;

  // 2. Walking plane.
  cv::Mat plane_grey;
  if (!options.plane_image.empty()) {
    plane_grey = ReadGreyImage(options.plane_image, "--plane");
    report.plane = CalibratePlaneFromBoard(report.model, plane_grey, options.plane_image.string(), options.plane);
  } else if (!options.plane_points.empty()) {
    report.plane = CalibratePlaneFromPoints(report.model, ReadPlanePointsFile(options.plane_points),
                                            options.plane_points.string());
  }
  if (report.plane) {
    report.model.has_plane = true;
    report.model.lab_from_undistorted_px = report.plane->lab_from_undistorted_px;
  }
  report.summary = MakeSummary(report, options);

  // 3. Outputs: re-check images (built in a temporary folder, then renamed), summary, and the
  // calibration file last, so that its presence means everything else is there too.
  const fs::path parent = options.out.has_parent_path() ? options.out.parent_path() : fs::path(".");
  EnsureDirectory(parent);
  if (options.check_images) {
    const fs::path tmp_dir = parent / Cat(".", report.check_dir.filename().string(), ".tmp-", ::getpid());
    fs::remove_all(tmp_dir, ec);
    try {
      EnsureDirectory(tmp_dir);
      WriteCheckImages(tmp_dir, report, options, plane_grey);
      fs::remove_all(report.check_dir, ec);
      fs::rename(tmp_dir, report.check_dir, ec);
      if (ec) throw InputError(Cat(report.check_dir.string(), ": cannot create folder: ", ec.message()));
    } catch (...) {
      fs::remove_all(tmp_dir, ec);
      throw;
    }
  }
  WriteJsonFile(report.summary_file, report.summary);
  const IntrinsicsResult& in = report.intrinsics;
  WriteCalibrationFile(options.out, report.model, [&](cv::FileStorage& f) {
    f << "rms" << in.rms_px;
    f << "distortion_model" << ToString(options.intrinsics.model);
    f << "calibration_flags" << in.calibration_flags;
    f << "board_width" << options.intrinsics.board.columns;
    f << "board_height" << options.intrinsics.board.rows;
    f << "square_size" << options.intrinsics.board.square_m;
    f << "coverage" << in.coverage;
    if (report.plane) {
      f << "plane_method" << report.plane->method;
      f << "plane_residual_rms_px" << report.plane->residual_rms_px;
      f << "plane_residual_rms_m" << report.plane->residual_rms_m;
    }
  });
  return report;
}

}  // namespace sagitta
