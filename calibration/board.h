// Checkerboard description and detection (OpenCV chessboard detectors with subpixel corners).
//
// A board is given by its INNER corners, columns x rows (e.g. 9x6 for a board of 10x7 squares),
// and its square size in metres. Corners are returned row-major in the pattern's own order
// (OpenCV's), image pixels of the raw (distorted) image.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

namespace sagitta {

struct BoardSpec {
  int columns = 9;       // inner corners along a row
  int rows = 6;          // inner corners along a column
  double square_m = 0.0; // side of one square, metres (> 0)

  cv::Size PatternSize() const { return {columns, rows}; }
  int CornerCount() const { return columns * rows; }
  std::string ToString() const;  // "9x6"
};

// Parses "COLSxROWS" (inner corners, each 2..100) with square size `square_m` (> 0). `option`
// names the option in the InputError message (e.g. "--board").
BoardSpec ParseBoardSpec(std::string_view text, double square_m, std::string_view option = "--board");

enum class CornerDetector {
  kClassic,  // cv::findChessboardCorners + cv::cornerSubPix (what OpenCV's calibration sample does)
  kSector,   // cv::findChessboardCornersSB with CALIB_CB_ACCURACY | CALIB_CB_EXHAUSTIVE
};
CornerDetector ParseCornerDetector(std::string_view text);  // "classic" | "sb"
const char* ToString(CornerDetector d);

struct DetectOptions {
  CornerDetector detector = CornerDetector::kClassic;
  // cornerSubPix half window (px) for the classic detector. 0 = automatic: the largest half
  // window that stays inside one square, floor(min corner spacing / 2) - 1, capped at 11 (the
  // OpenCV sample's fixed value, which overlaps neighbouring corners on steep views).
  int subpix_half_window_px = 0;
};

struct BoardDetection {
  bool found = false;
  std::vector<cv::Point2f> corners;  // CornerCount() corners, row-major, raw image px
  double edge_width_px = 0.0;        // cv::estimateChessboardSharpness: 10-90% edge rise width
  int subpix_half_window_px = 0;     // the cornerSubPix half window used (classic detector)
};

// Finds the board in an 8-bit grey image. Not finding it is not an error (found = false).
BoardDetection DetectBoard(const cv::Mat& grey, const BoardSpec& board, const DetectOptions& options);

// The board's real size when it is at least `board` (cv::findChessboardCornersSB with
// CALIB_CB_LARGER), as detected inner corners (columns x rows in OpenCV's order, possibly
// transposed); an empty size if the sector detector does not find it.
cv::Size DetectLargerBoard(const cv::Mat& grey, const BoardSpec& board);

// The board's corners in its own plane, metres, row-major like the detections, z = 0.
std::vector<cv::Point3f> BoardObjectPoints(const BoardSpec& board);

// Smallest distance between horizontally or vertically adjacent corners, px.
double MinCornerSpacing(const std::vector<cv::Point2f>& corners, const BoardSpec& board);

}  // namespace sagitta
