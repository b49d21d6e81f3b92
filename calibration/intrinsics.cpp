#include "calibration/intrinsics.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>
#include <set>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace sagitta {
namespace fs = std::filesystem;

DistortionModel ParseDistortionModel(std::string_view text) {
  if (text == "default") return DistortionModel::kStandard;
  if (text == "rational") return DistortionModel::kRational;
  throw InputError(Cat("option --model = ", text, ": must be default or rational"));
}

const char* ToString(DistortionModel m) {
  return m == DistortionModel::kStandard ? "default" : "rational";
}

const char* ToString(ViewStatus s) {
  switch (s) {
    case ViewStatus::kUsed: return "used";
    case ViewStatus::kNoBoard: return "no_board";
    case ViewStatus::kBlurred: return "blurred";
    case ViewStatus::kDuplicate: return "duplicate";
    case ViewStatus::kOutlier: return "outlier";
  }
  return "?";
}

void IntrinsicsOptions::Check() const {
  SAGITTA_CHECK_OPTION(board.columns >= 2 && board.rows >= 2, "--board", board.ToString(), ">= 2x2");
  SAGITTA_CHECK_OPTION(board.square_m > 0 && std::isfinite(board.square_m), "--square", board.square_m, "> 0");
  SAGITTA_CHECK_OPTION(detect.subpix_half_window_px >= 0 && detect.subpix_half_window_px <= 50,
                       "--subpix-window", detect.subpix_half_window_px, "0 (auto) .. 50");
  SAGITTA_CHECK_OPTION(max_edge_width_px > 0, "--max-edge-width", max_edge_width_px, "> 0");
  SAGITTA_CHECK_OPTION(outlier_factor > 1, "outlier_factor", outlier_factor, "> 1");
  SAGITTA_CHECK_OPTION(outlier_floor_px >= 0, "outlier_floor_px", outlier_floor_px, ">= 0");
  SAGITTA_CHECK_OPTION(min_views >= 3, "--min-views", min_views, ">= 3");
  SAGITTA_CHECK_OPTION(min_coverage >= 0 && min_coverage <= 1, "--min-coverage", min_coverage, "in [0, 1]");
  SAGITTA_CHECK_OPTION(max_views >= min_views, "--max-views", max_views, Cat(">= --min-views (", min_views, ")"));
  SAGITTA_CHECK_OPTION(video_candidates >= max_views, "video_candidates", video_candidates, ">= --max-views");
  SAGITTA_CHECK_OPTION(min_view_change >= 0 && min_view_change < 1, "min_view_change", min_view_change, "in [0, 1)");
}

namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
  return kExt.count(ext) > 0;
}

cv::Mat ToGrey(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

void Detect(ViewRecord* v, const IntrinsicsOptions& options) {
  v->detection = DetectBoard(v->grey, options.board, options.detect);
  if (!v->detection.found) {
    v->status = ViewStatus::kNoBoard;
  } else if (v->detection.edge_width_px > options.max_edge_width_px) {
    v->status = ViewStatus::kBlurred;
  } else {
    v->status = ViewStatus::kUsed;
  }
}

// Largest corner displacement between two detections of the same board, px: a change of tilt
// moves the board's edges even when its centre stays put. A symmetric board can be reported in
// reverse order from one frame to the next; take the smaller of both orders.
double MaxDisplacement(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double direct = 0, reversed = 0;
  const size_t n = a.size();
  for (size_t i = 0; i < n; ++i) {
    direct = std::max(direct, cv::norm(a[i] - b[i]));
    reversed = std::max(reversed, cv::norm(a[i] - b[n - 1 - i]));
  }
  return std::min(direct, reversed);
}

double Median(std::vector<double> v) {
  SAGITTA_CHECK(!v.empty());
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

double BoardCoverage(const std::vector<std::vector<cv::Point2f>>& corners, const BoardSpec& board,
                     cv::Size image_size) {
  // Rasterise at 1/4 scale: plenty for a fraction reported to two decimals.
  constexpr double kScale = 0.25;
  cv::Mat mask = cv::Mat::zeros(std::max(1, static_cast<int>(image_size.height * kScale)),
                                std::max(1, static_cast<int>(image_size.width * kScale)), CV_8U);
  for (const auto& c : corners) {
    const int w = board.columns, h = board.rows;
    const std::vector<cv::Point2f> quad = {c[0], c[w - 1], c[(h - 1) * w + w - 1], c[(h - 1) * w]};
    std::vector<cv::Point> poly;
    for (const cv::Point2f& p : quad) poly.emplace_back(cvRound(p.x * kScale), cvRound(p.y * kScale));
    cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  }
  return static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

std::vector<ViewRecord> CollectFolderViews(const fs::path& dir, const IntrinsicsOptions& options) {
  options.Check();
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && IsImageFile(e.path())) files.push_back(e.path());
  }
  if (ec) throw InputError(Cat(dir.string(), ": cannot list directory: ", ec.message()));
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw InputError(Cat(dir.string(), ": no images (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm) in the --intrinsics folder"));
  }
  std::vector<ViewRecord> views;
  cv::Size size;
  for (const fs::path& f : files) {
    ViewRecord v;
    v.name = f.filename().string();
    cv::Mat img;
    try {
      img = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      img.release();
    }
    if (img.empty() || img.depth() != CV_8U) {
      throw InputError(Cat(f.string(), ": cannot decode image (corrupt, empty or not 8-bit)"));
    }
    v.grey = ToGrey(img);
    if (views.empty()) size = v.grey.size();
    if (v.grey.size() != size) {
      throw InputError(Cat(f.string(), ": image is ", v.grey.cols, "x", v.grey.rows, ", the first view (",
                           views.front().name, ") is ", size.width, "x", size.height,
                           "; all views must come from the same camera setting"));
    }
    Detect(&v, options);
    views.push_back(std::move(v));
  }
  return views;
}

std::vector<ViewRecord> CollectVideoViews(const fs::path& video, const IntrinsicsOptions& options) {
  options.Check();
  cv::VideoCapture cap;
  try {
    cap.open(video.string(), cv::CAP_FFMPEG);
  } catch (const cv::Exception&) {
  }
  if (!cap.isOpened()) throw InputError(Cat(video.string(), ": cannot open as a video (FFmpeg could not decode it)"));
  const double reported = cap.get(cv::CAP_PROP_FRAME_COUNT);
  const int frame_count = std::isfinite(reported) && reported > 0 ? static_cast<int>(reported) : 0;
  // Examine every stride-th frame so the candidates spread over the whole clip; decode
  // sequentially (seeking is frame-inexact for many codecs, which would break determinism).
  const int stride = std::max(1, frame_count / options.video_candidates);
  std::vector<ViewRecord> candidates;
  cv::Mat frame;
  int decoded = 0;
  for (int index = 0;; ++index) {
    if (index % stride != 0) {
      if (!cap.grab()) break;
      continue;
    }
    if (!cap.read(frame) || frame.empty()) break;
    ++decoded;
    ViewRecord v;
    v.name = Cat("frame_", std::string(6 - std::min<size_t>(6, std::to_string(index).size()), '0'), index);
    v.grey = ToGrey(frame).clone();
    Detect(&v, options);
    if (v.status == ViewStatus::kUsed) {
      const double diag = std::hypot(v.grey.cols, v.grey.rows);
      for (const ViewRecord& k : candidates) {
        if (k.status == ViewStatus::kUsed &&
            MaxDisplacement(k.detection.corners, v.detection.corners) < options.min_view_change * diag) {
          v.status = ViewStatus::kDuplicate;
          break;
        }
      }
    }
    if (v.status != ViewStatus::kUsed) v.grey.release();  // keep memory bounded on long clips
    candidates.push_back(std::move(v));
  }
  if (decoded == 0) throw InputError(Cat(video.string(), ": no frame could be decoded"));
  // More distinct views than wanted: keep an even subset over the clip.
  std::vector<size_t> used;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].status == ViewStatus::kUsed) used.push_back(i);
  }
  if (static_cast<int>(used.size()) > options.max_views) {
    std::set<size_t> keep;
    for (int k = 0; k < options.max_views; ++k) {
      keep.insert(used[static_cast<size_t>(std::llround(k * (used.size() - 1.0) / (options.max_views - 1.0)))]);
    }
    for (size_t i : used) {
      if (!keep.count(i)) {
        candidates[i].status = ViewStatus::kDuplicate;
        candidates[i].grey.release();
      }
    }
  }
  return candidates;
}

IntrinsicsResult CalibrateIntrinsics(std::vector<ViewRecord> views, const std::string& source,
                                     const IntrinsicsOptions& options) {
  options.Check();
  IntrinsicsResult result;
  if (static_cast<int>(views.size()) < options.min_views) {
    throw InputError(Cat(source, ": only ", views.size(), " view(s); need at least ", options.min_views,
                         " views of the board from different angles (--min-views)"));
  }
  int found = 0, blurred = 0;
  cv::Size size;
  for (const ViewRecord& v : views) {
    if (v.detection.found) ++found;
    if (v.status == ViewStatus::kBlurred) ++blurred;
    if (!v.grey.empty()) size = v.grey.size();
  }
  if (found == 0) {
    throw InputError(Cat(source, ": no ", options.board.ToString(), " board found in any of the ", views.size(),
                         " views; check --board (INNER corners, e.g. 9x6 for 10x7 squares)"));
  }
  // The classic detector happily reports an 8x6 sub-grid of a 9x6 board, which would calibrate
  // with the wrong geometry only if the user's square size is also wrong -- but the sub-grid
  // wanders between views. Ask the sector detector for the board's real size on a few views.
  int checked = 0;
  for (const ViewRecord& v : views) {
    if (!v.detection.found || v.grey.empty() || checked >= 3) continue;
    ++checked;
    const cv::Size actual = DetectLargerBoard(v.grey, options.board);
    if (actual.area() > options.board.CornerCount()) {
      throw InputError(Cat(source, ": view ", v.name, " shows a board of ", std::max(actual.width, actual.height), "x",
                           std::min(actual.width, actual.height), " inner corners, not --board ",
                           options.board.ToString()));
    }
    if (actual.area() == options.board.CornerCount()) break;
  }
  for (const ViewRecord& v : views) {
    if (v.status == ViewStatus::kBlurred) {
      result.messages.push_back(Cat("view ", v.name, " skipped: board edges ", v.detection.edge_width_px,
                                    " px wide > --max-edge-width ", options.max_edge_width_px));
    }
  }

  const std::vector<cv::Point3f> board_pts = BoardObjectPoints(options.board);
  int flags = 0;
  cv::Matx33d k0 = cv::Matx33d::eye();  // with CALIB_FIX_ASPECT_RATIO, fx/fy is taken from here
  if (options.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (options.model == DistortionModel::kRational) flags |= cv::CALIB_RATIONAL_MODEL;
  result.calibration_flags = flags;

  for (int round = 0;; ++round) {
    std::vector<size_t> used;
    for (size_t i = 0; i < views.size(); ++i) {
      if (views[i].status == ViewStatus::kUsed) used.push_back(i);
    }
    if (static_cast<int>(used.size()) < options.min_views) {
      throw ProcessingError(Cat(source, ": only ", used.size(), " usable views (board found in ", found, " of ",
                                views.size(), ", ", blurred, " blurred, ",
                                found - blurred - static_cast<int>(used.size()),
                                " duplicate or outlier); need at least ", options.min_views));
    }
    std::vector<std::vector<cv::Point3f>> object(used.size(), board_pts);
    std::vector<std::vector<cv::Point2f>> image;
    for (size_t i : used) image.push_back(views[i].detection.corners);
    cv::Mat k(k0), d, per_view, std_intr;
    std::vector<cv::Mat> rvecs, tvecs;
    double rms = 0;
    try {
      rms = cv::calibrateCamera(object, image, size, k, d, rvecs, tvecs, std_intr, cv::noArray(), per_view,
                                flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, DBL_EPSILON));
    } catch (const cv::Exception& e) {
      throw ProcessingError(Cat(source, ": cv::calibrateCamera failed on ", used.size(), " views: ", e.err));
    }
    if (!std::isfinite(rms) || !cv::checkRange(k) || !cv::checkRange(d)) {
      throw ProcessingError(Cat(source, ": calibration diverged (non-finite result) on ", used.size(), " views"));
    }
    std::vector<double> errors(per_view.begin<double>(), per_view.end<double>());
    for (size_t j = 0; j < used.size(); ++j) views[used[j]].rms_px = errors[j];

    bool dropped = false;
    if (options.drop_outliers && round < 3) {
      const double threshold = std::max(options.outlier_factor * Median(errors), options.outlier_floor_px);
      for (size_t j = 0; j < used.size(); ++j) {
        if (errors[j] > threshold) {
          views[used[j]].status = ViewStatus::kOutlier;
          result.messages.push_back(Cat("view ", views[used[j]].name, " dropped as an outlier: RMS ", errors[j],
                                        " px > ", threshold, " px (max of ", options.outlier_factor,
                                        " x median, ", options.outlier_floor_px, " px)"));
          dropped = true;
        }
      }
    }
    if (dropped) continue;

    result.rms_px = rms;
    result.model.image_width = size.width;
    result.model.image_height = size.height;
    result.model.camera_matrix = cv::Matx33d(k);
    // OpenCV may return the coefficient vector padded to 14 entries; keep the model's own.
    const size_t n_coef = options.model == DistortionModel::kRational ? 8 : 5;
    result.model.distortion.assign(d.begin<double>(), d.end<double>());
    SAGITTA_CHECK(result.model.distortion.size() >= n_coef, "n=", result.model.distortion.size());
    result.model.distortion.resize(n_coef);
    // Standard deviations in OpenCV's order fx, fy, cx, cy, k1, k2, p1, p2, k3, ...
    result.std_dev.assign(std_intr.begin<double>(), std_intr.begin<double>() + 4 + static_cast<long>(n_coef));
    std::vector<std::vector<cv::Point2f>> used_corners;
    for (size_t i : used) used_corners.push_back(views[i].detection.corners);
    result.coverage = BoardCoverage(used_corners, options.board, size);
    break;
  }
  // A view that was an outlier in an earlier round keeps its last RMS; views not used have none.
  if (result.coverage < options.min_coverage) {
    throw ProcessingError(Cat(source, ": the used boards cover only ", std::round(result.coverage * 1000) / 10,
                              "% of the image (need ", options.min_coverage * 100,
                              "%, --min-coverage); add views with the board near the edges and corners"));
  }
  result.views = std::move(views);
  return result;
}

}  // namespace sagitta
