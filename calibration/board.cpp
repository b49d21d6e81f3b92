#include "calibration/board.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta {

std::string BoardSpec::ToString() const { return Cat(columns, "x", rows); }

BoardSpec ParseBoardSpec(std::string_view text, double square_m, std::string_view option) {
  const size_t x = text.find_first_of("xX");
  int cols = 0, rows = 0;
  bool ok = x != std::string_view::npos;
  if (ok) {
    const std::string_view a = text.substr(0, x), b = text.substr(x + 1);
    auto ra = std::from_chars(a.data(), a.data() + a.size(), cols);
    auto rb = std::from_chars(b.data(), b.data() + b.size(), rows);
    ok = ra.ec == std::errc() && ra.ptr == a.data() + a.size() && rb.ec == std::errc() &&
         rb.ptr == b.data() + b.size();
  }
  if (!ok || cols < 2 || rows < 2 || cols > 100 || rows > 100) {
    throw InputError(Cat("option ", option, " = ", text,
                         ": must be COLSxROWS inner corners, each 2..100 (e.g. 9x6 for 10x7 squares)"));
  }
  SAGITTA_CHECK_OPTION(std::isfinite(square_m) && square_m > 0 && square_m < 10, "square size (m)",
                       square_m, "> 0 and < 10 metres");
  return BoardSpec{cols, rows, square_m};
}

CornerDetector ParseCornerDetector(std::string_view text) {
  if (text == "classic") return CornerDetector::kClassic;
  if (text == "sb") return CornerDetector::kSector;
  throw InputError(Cat("option --detector = ", text, ": must be classic or sb"));
}

const char* ToString(CornerDetector d) { return d == CornerDetector::kClassic ? "classic" : "sb"; }

double MinCornerSpacing(const std::vector<cv::Point2f>& corners, const BoardSpec& board) {
  SAGITTA_CHECK(static_cast<int>(corners.size()) == board.CornerCount());
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.columns; ++c) {
      const cv::Point2f& p = corners[r * board.columns + c];
      if (c + 1 < board.columns) best = std::min(best, cv::norm(p - corners[r * board.columns + c + 1]));
      if (r + 1 < board.rows) best = std::min(best, cv::norm(p - corners[(r + 1) * board.columns + c]));
    }
  }
  return best;
}

BoardDetection DetectBoard(const cv::Mat& grey, const BoardSpec& board, const DetectOptions& options) {
  SAGITTA_CHECK(grey.type() == CV_8UC1, "type=", grey.type());
  BoardDetection det;
  if (options.detector == CornerDetector::kClassic) {
    det.found = cv::findChessboardCorners(
        grey, board.PatternSize(), det.corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!det.found) return det;
    int half = options.subpix_half_window_px;
    if (half <= 0) {
      // A window reaching into the next square pulls the corner toward the neighbour's
      // gradients; keep it inside one square.
      half = std::clamp(static_cast<int>(std::floor(MinCornerSpacing(det.corners, board) / 2.0)) - 1, 2, 11);
    }
    det.subpix_half_window_px = half;
    cv::cornerSubPix(grey, det.corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
  } else {
    det.found = cv::findChessboardCornersSB(
        grey, board.PatternSize(), det.corners,
        cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    if (!det.found) return det;
  }
  if (static_cast<int>(det.corners.size()) != board.CornerCount()) {
    det.found = false;
    return det;
  }
  det.edge_width_px = cv::estimateChessboardSharpness(grey, board.PatternSize(), det.corners)[0];
  return det;
}

cv::Size DetectLargerBoard(const cv::Mat& grey, const BoardSpec& board) {
  std::vector<cv::Point2f> corners;
  cv::Mat meta;
  const bool found = cv::findChessboardCornersSB(grey, board.PatternSize(), corners,
                                                 cv::CALIB_CB_LARGER | cv::CALIB_CB_NORMALIZE_IMAGE, meta);
  if (!found || meta.empty()) return {};
  return meta.size();
}

std::vector<cv::Point3f> BoardObjectPoints(const BoardSpec& board) {
  std::vector<cv::Point3f> pts;
  pts.reserve(board.CornerCount());
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.columns; ++c) {
      pts.emplace_back(static_cast<float>(c * board.square_m), static_cast<float>(r * board.square_m), 0.0f);
    }
  }
  return pts;
}

}  // namespace sagitta
