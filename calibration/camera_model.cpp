#include "calibration/camera_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool IsFinite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

bool ValidDistortionCount(size_t n) {
  return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

// Collects the finite points (their indices in `index`) so OpenCV never sees a NaN: its
// iterative undistortion would spread it, and projectPoints asserts on nothing but returns junk.
std::vector<cv::Point2d> FinitePoints(std::span<const Eigen::Vector2d> pts, std::vector<size_t>* index) {
  std::vector<cv::Point2d> out;
  out.reserve(pts.size());
  index->clear();
  for (size_t i = 0; i < pts.size(); ++i) {
    if (IsFinite(pts[i])) {
      out.emplace_back(pts[i].x(), pts[i].y());
      index->push_back(i);
    }
  }
  return out;
}

cv::Mat DistortionMat(const CameraModel& model) {
  if (model.distortion.empty()) return cv::Mat::zeros(5, 1, CV_64F);
  return cv::Mat(model.distortion, /*copyData=*/true).reshape(1, static_cast<int>(model.distortion.size()));
}

void RequirePlane(const CameraModel& model, const char* what) {
  if (!model.has_plane) {
    throw InputError(Cat(what, ": the calibration has no walking-plane homography (run 'sagitta "
                               "calibrate' with --plane or --plane-points)"));
  }
}

// A calibration file is a few kB of text, read once (no second open of a path that may have
// changed), checked for its shape (CheckCalibrationYamlShape) and parsed from memory.
constexpr std::uintmax_t kMaxCalibrationBytes = 1 << 20;

bool IsKeyChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// A scalar or flow-list value as OpenCV writes it: a number or word, a quoted string, a tag, or
// the opening of a list of numbers ("[ 1., 2.," ... possibly closed on this line).
bool IsPlainValue(std::string_view v) {
  if (v.empty() || v == "!!opencv-matrix") return true;
  if (v.front() == '"') {
    return v.size() >= 2 && v.back() == '"' && v.substr(1, v.size() - 2).find('"') == std::string_view::npos;
  }
  if (v.front() == '[') v.remove_prefix(1);
  return v.find_first_not_of("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_.+-, ]") ==
         std::string_view::npos;
}

// OpenCV 4.6's FileStorage parser never returns on some malformed YAML (NUL bytes, a second
// "%YAML" directive after "---", garbage after "---": each found by fuzz/calibration_fuzz), so it
// only ever sees text of the shape OpenCV and sagitta write: "%YAML:1.0", "---", then lines of
// "key: value" (indented by spaces), continuation lines of a list of numbers inside a "[ ... ]"
// opened by a value (a matrix's data), comments and blank lines, in printable ASCII. Anything else
// is refused, naming the line. (Continuation lines after a value that is not an open list, e.g.
// "co: d" then " 1" and "   -02", also made the parser loop forever: a later fuzz finding.)
void CheckCalibrationYamlShape(const std::string& text, const fs::path& path) {
  std::size_t begin = 0;
  bool list_open = false;  // a value opened "[" and no line has closed it yet
  for (int line = 1; begin < text.size(); ++line) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string_view l = std::string_view(text).substr(begin, end - begin);
    begin = end + 1;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    auto refuse = [&](const char* why) {
      throw InputError(Cat(path.string(), ":", line, ": ", why,
                           ": not a YAML calibration file as `sagitta calibrate` or OpenCV write it"));
    };
    for (char c : l) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u > 0x7e) {
        refuse(c == '\t' ? "a tab (YAML indents with spaces)"
                         : u < 0x20 ? "a control character" : "a byte that is not printable ASCII");
      }
    }
    if (line == 1) {
      if (l != "%YAML:1.0" && l != "%YAML 1.0") refuse("the first line must be %YAML:1.0");
      continue;
    }
    if (line == 2) {
      if (l != "---") refuse("the second line must be ---");
      continue;
    }
    const std::size_t indent = l.find_first_not_of(' ');
    if (indent == std::string_view::npos || l[indent] == '#') continue;  // blank line, comment
    l.remove_prefix(indent);
    std::size_t k = 0;
    while (k < l.size() && IsKeyChar(l[k])) ++k;
    if (k > 0 && k < l.size() && l[k] == ':' && (k + 1 == l.size() || l[k + 1] == ' ')) {
      std::string_view v = l.substr(k + 1);
      const std::size_t first = v.find_first_not_of(' ');
      v = first == std::string_view::npos ? std::string_view() : v.substr(first);
      if (!IsPlainValue(v)) refuse("a value OpenCV would not write");
      if (list_open) refuse("a key inside an unclosed [ ] list");
      list_open = !v.empty() && v.front() == '[' && v.find(']') == std::string_view::npos;
    } else if (indent == 0 || l.find_first_not_of("0123456789eE.+-, ]") != std::string_view::npos) {
      refuse("neither 'key: value' nor a continued list of numbers");
    } else if (!list_open) {
      refuse("a continued list of numbers outside a [ ] list");
    } else if (l.find(']') != std::string_view::npos) {
      list_open = false;
    }
  }
}

std::string ReadCalibrationText(const fs::path& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(Cat(path.string(), ": cannot open calibration file"));
  if (size > kMaxCalibrationBytes) {
    throw InputError(Cat(path.string(), ": is ", size, " bytes; a calibration file is a few kB of text (limit ",
                         kMaxCalibrationBytes, ")"));
  }
  std::string text = ReadTextFile(path);
  if (text.empty()) throw InputError(Cat(path.string(), ": is empty, expected an OpenCV FileStorage calibration file"));
  CheckCalibrationYamlShape(text, path);
  return text;
}

double ReadFiniteReal(const cv::FileNode& node, const fs::path& path, const char* key) {
  if (node.empty() || (!node.isReal() && !node.isInt())) {
    throw InputError(Cat(path.string(), ": key '", key, "' is missing or not a number"));
  }
  const double v = static_cast<double>(node);
  if (!std::isfinite(v)) throw InputError(Cat(path.string(), ": key '", key, "' is not finite"));
  return v;
}

cv::Mat ReadMatrix(const cv::FileStorage& fsr, const fs::path& path, const char* key) {
  const cv::FileNode node = fsr[key];
  if (node.empty()) throw InputError(Cat(path.string(), ": key '", key, "' is missing"));
  // Sizes are checked before OpenCV allocates: a mangled 'rows'/'cols' once asked it for 48 GB
  // (found by fuzz/calibration_fuzz). Calibration matrices are at most 3x3 / 1x14.
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!node.isMap() || !rows.isInt() || !cols.isInt() || !data.isSeq()) {
    throw InputError(Cat(path.string(), ": key '", key, "' is not an OpenCV matrix (rows, cols, dt, data)"));
  }
  const int nr = static_cast<int>(rows), nc = static_cast<int>(cols);
  if (nr < 1 || nc < 1 || nr > 16 || nc > 16 || data.size() != static_cast<std::size_t>(nr) * nc) {
    throw InputError(Cat(path.string(), ": key '", key, "' has rows x cols = ", nr, "x", nc, " and ", data.size(),
                         " data values (at most 16x16, rows x cols values)"));
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    throw InputError(Cat(path.string(), ": key '", key, "' is not an OpenCV matrix"));
  }
  if (m.empty() || m.dims != 2 || m.channels() != 1) {
    throw InputError(Cat(path.string(), ": key '", key, "' is not a single-channel 2-D OpenCV matrix"));
  }
  m.convertTo(m, CV_64F);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (!std::isfinite(m.at<double>(r, c))) {
        throw InputError(Cat(path.string(), ": key '", key, "' has a non-finite entry at (", r, ",", c, ")"));
      }
    }
  }
  return m;
}

}  // namespace

namespace {
CameraModel ReadCalibrationFileUnguarded(const fs::path& path);
}  // namespace

CameraModel ReadCalibrationFile(const fs::path& path) {
  // OpenCV's FileStorage parser throws cv::Exception and, on some malformed files,
  // std::length_error (found by fuzz/calibration_fuzz): any of them means a bad file.
  try {
    return ReadCalibrationFileUnguarded(path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {
    throw InputError(Cat(path.string(), ": not a valid OpenCV FileStorage (YAML/XML/JSON) calibration file"));
  }
}

namespace {
CameraModel ReadCalibrationFileUnguarded(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(Cat(path.string(), ": cannot open calibration file"));
  const std::string text = ReadCalibrationText(path);
  cv::FileStorage fsr;
  try {
    fsr.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception&) {
    throw InputError(Cat(path.string(), ": not an OpenCV FileStorage (YAML/XML/JSON) file"));
  }
  if (!fsr.isOpened()) throw InputError(Cat(path.string(), ": not an OpenCV FileStorage (YAML/XML/JSON) file"));

  CameraModel model;
  const double w = ReadFiniteReal(fsr["image_width"], path, "image_width");
  const double h = ReadFiniteReal(fsr["image_height"], path, "image_height");
  if (w < 1 || h < 1 || w > 100000 || h > 100000 || w != std::floor(w) || h != std::floor(h)) {
    throw InputError(Cat(path.string(), ": key 'image_width'/'image_height' = ", w, "x", h,
                         ": must be positive integers up to 100000"));
  }
  model.image_width = static_cast<int>(w);
  model.image_height = static_cast<int>(h);

  const cv::Mat k = ReadMatrix(fsr, path, "camera_matrix");
  if (k.rows != 3 || k.cols != 3) {
    throw InputError(Cat(path.string(), ": key 'camera_matrix' is ", k.rows, "x", k.cols, ", expected 3x3"));
  }
  model.camera_matrix = cv::Matx33d(k);
  if (!(model.camera_matrix(0, 0) > 0) || !(model.camera_matrix(1, 1) > 0) ||
      model.camera_matrix(1, 0) != 0 || model.camera_matrix(2, 0) != 0 ||
      model.camera_matrix(2, 1) != 0 || model.camera_matrix(2, 2) != 1) {
    throw InputError(Cat(path.string(), ": key 'camera_matrix' is not [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0"));
  }

  const cv::Mat d = ReadMatrix(fsr, path, "distortion_coefficients");
  if ((d.rows != 1 && d.cols != 1) || !ValidDistortionCount(d.total())) {
    throw InputError(Cat(path.string(), ": key 'distortion_coefficients' has ", d.rows, "x", d.cols,
                         " values, expected a vector of 4, 5, 8, 12 or 14"));
  }
  model.distortion.assign(d.begin<double>(), d.end<double>());

  if (!fsr["homography"].empty()) {
    const cv::Mat hm = ReadMatrix(fsr, path, "homography");
    if (hm.rows != 3 || hm.cols != 3) {
      throw InputError(Cat(path.string(), ": key 'homography' is ", hm.rows, "x", hm.cols, ", expected 3x3"));
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) model.lab_from_undistorted_px(r, c) = hm.at<double>(r, c);
    }
    if (!(std::abs(model.lab_from_undistorted_px.determinant()) > 0)) {
      throw InputError(Cat(path.string(), ": key 'homography' is singular"));
    }
    model.has_plane = true;
  }
  return model;
}

}  // namespace

void WriteCalibrationFile(const fs::path& path, const CameraModel& model,
                          const std::function<void(cv::FileStorage&)>& write_extra) {
  SAGITTA_CHECK(model.image_width > 0 && model.image_height > 0);
  SAGITTA_CHECK(ValidDistortionCount(model.distortion.size()), "n=", model.distortion.size());
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  out << "image_width" << model.image_width;
  out << "image_height" << model.image_height;
  out << "camera_matrix" << cv::Mat(model.camera_matrix);
  out << "distortion_coefficients" << DistortionMat(model);
  if (model.has_plane) {
    cv::Mat h(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h.at<double>(r, c) = model.lab_from_undistorted_px(r, c);
    }
    out << "homography" << h;
    out << "world_frame"
        << "lab frame, metres: walking plane z = 0; x along the walkway toward the right of the image; "
           "y up, ground y = 0; z toward the camera. homography maps homogeneous undistorted "
           "pixels (cv::undistortPoints with P = camera_matrix) to (x, y, 1) on z = 0.";
  } else {
    out << "world_frame" << "none: intrinsics only (no walking-plane homography)";
  }
  if (write_extra) write_extra(out);
  AtomicWriteFile(path, out.releaseAndGetString());
}

std::vector<Eigen::Vector2d> UndistortPixels(const CameraModel& model,
                                             std::span<const Eigen::Vector2d> raw_px) {
  std::vector<Eigen::Vector2d> out(raw_px.size(), Eigen::Vector2d(kNaN, kNaN));
  std::vector<size_t> index;
  const std::vector<cv::Point2d> src = FinitePoints(raw_px, &index);
  if (src.empty()) return out;
  std::vector<cv::Point2d> dst;
  // The default cv::undistortPoints stops after 5 fixed-point iterations, which leaves tenths
  // of a pixel near the corners of a strongly distorted (action-camera) lens; iterate to 1e-6 px.
  cv::undistortPoints(src, dst, cv::Mat(model.camera_matrix), DistortionMat(model), cv::noArray(),
                      cv::Mat(model.camera_matrix),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-6));
  for (size_t i = 0; i < index.size(); ++i) {
    if (std::isfinite(dst[i].x) && std::isfinite(dst[i].y)) out[index[i]] = {dst[i].x, dst[i].y};
  }
  return out;
}

std::vector<Eigen::Vector2d> DistortPixels(const CameraModel& model,
                                           std::span<const Eigen::Vector2d> undistorted_px) {
  std::vector<Eigen::Vector2d> out(undistorted_px.size(), Eigen::Vector2d(kNaN, kNaN));
  std::vector<size_t> index;
  const std::vector<cv::Point2d> src = FinitePoints(undistorted_px, &index);
  if (src.empty()) return out;
  // Back to normalised rays (z = 1) and through cv::projectPoints, so every distortion model
  // OpenCV knows is applied exactly as calibrateCamera estimated it.
  const cv::Matx33d k_inv = model.camera_matrix.inv();
  std::vector<cv::Point3d> rays;
  rays.reserve(src.size());
  for (const cv::Point2d& p : src) {
    const cv::Vec3d r = k_inv * cv::Vec3d(p.x, p.y, 1.0);
    rays.emplace_back(r[0] / r[2], r[1] / r[2], 1.0);
  }
  std::vector<cv::Point2d> dst;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(model.camera_matrix),
                    DistortionMat(model), dst);
  for (size_t i = 0; i < index.size(); ++i) out[index[i]] = {dst[i].x, dst[i].y};
  return out;
}

std::vector<Eigen::Vector2d> PixelToLab(const CameraModel& model, std::span<const Eigen::Vector2d> raw_px) {
  RequirePlane(model, "PixelToLab");
  std::vector<Eigen::Vector2d> out = UndistortPixels(model, raw_px);
  const Eigen::Matrix3d& h = model.lab_from_undistorted_px;
  // The homography's overall sign is arbitrary; points on the same side of the plane's horizon
  // as the principal point (always on the plane for a camera filming the walkway) are in front.
  const Eigen::Vector3d pp(model.camera_matrix(0, 2), model.camera_matrix(1, 2), 1.0);
  const double w_ref = (h * pp).z();
  for (Eigen::Vector2d& p : out) {
    if (!IsFinite(p)) continue;
    const Eigen::Vector3d q = h * p.homogeneous();
    if (!(q.z() * w_ref > 0)) {
      p = {kNaN, kNaN};
    } else {
      p = q.hnormalized();
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> LabToPixel(const CameraModel& model, std::span<const Eigen::Vector2d> lab_m) {
  RequirePlane(model, "LabToPixel");
  const Eigen::Matrix3d h_inv = model.lab_from_undistorted_px.inverse();
  std::vector<Eigen::Vector2d> undist(lab_m.size(), Eigen::Vector2d(kNaN, kNaN));
  for (size_t i = 0; i < lab_m.size(); ++i) {
    if (!IsFinite(lab_m[i])) continue;
    const Eigen::Vector3d q = h_inv * lab_m[i].homogeneous();
    if (q.z() != 0) undist[i] = q.hnormalized();
  }
  return DistortPixels(model, undist);
}

}  // namespace sagitta
