#include "tracker/blob_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta {

void BlobDetectorOptions::Check() const {
  SAGITTA_CHECK_OPTION(threshold > 0.0 && threshold < 255.0, "threshold", threshold, "in (0, 255)");
  SAGITTA_CHECK_OPTION(min_area_px >= 1.0, "min_area_px", min_area_px, ">= 1");
  SAGITTA_CHECK_OPTION(max_area_px > min_area_px, "max_area_px", max_area_px, "> min_area_px");
  SAGITTA_CHECK_OPTION(min_circularity >= 0.0 && min_circularity < 1.0, "min_circularity",
                       min_circularity, "in [0, 1)");
  SAGITTA_CHECK_OPTION(min_contrast > 0.0 && min_contrast < 255.0, "min_contrast", min_contrast,
                       "in (0, 255)");
  if (marker == MarkerKind::kColor) {
    SAGITTA_CHECK_OPTION(hsv_low[0] <= 180 && hsv_high[0] <= 180, "hsv hue",
                         Cat(int(hsv_low[0]), "..", int(hsv_high[0])), "in 0..180");
    SAGITTA_CHECK_OPTION(hsv_low[1] <= hsv_high[1] && hsv_low[2] <= hsv_high[2], "hsv S,V range",
                         Cat(int(hsv_low[1]), ",", int(hsv_low[2]), "..", int(hsv_high[1]), ",",
                             int(hsv_high[2])),
                         "low <= high");
  }
}

BlobDetector::BlobDetector(const BlobDetectorOptions& options) : options_(options) {
  options_.Check();
}

void BlobDetector::ToIntensity(const cv::Mat& bgr, cv::Rect roi, cv::Mat* dst) {
  const cv::Mat src = bgr(roi);
  if (options_.marker == MarkerKind::kWhite) {
    // White markers are bright in every channel; skin, clothes and most walls have at least one
    // dark channel, so the minimum over B, G, R separates them far better than luminance.
    dst->create(src.size(), CV_8UC1);
    for (int y = 0; y < src.rows; ++y) {
      const uchar* p = src.ptr<uchar>(y);
      uchar* q = dst->ptr<uchar>(y);
      for (int x = 0; x < src.cols; ++x, p += 3) q[x] = std::min(p[0], std::min(p[1], p[2]));
    }
    return;
  }
  cv::cvtColor(src, hsv_, cv::COLOR_BGR2HSV);
  const cv::Vec3b lo = options_.hsv_low, hi = options_.hsv_high;
  if (lo[0] <= hi[0]) {
    cv::inRange(hsv_, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), mask_);
  } else {  // hue range wrapping round 180 (red)
    cv::Mat a, b;
    cv::inRange(hsv_, cv::Scalar(lo[0], lo[1], lo[2]), cv::Scalar(180, hi[1], hi[2]), a);
    cv::inRange(hsv_, cv::Scalar(0, lo[1], lo[2]), cv::Scalar(hi[0], hi[1], hi[2]), b);
    cv::bitwise_or(a, b, mask_);
  }
  // Marker-ness: the V channel where the colour is in range, 0 elsewhere.
  dst->create(src.size(), CV_8UC1);
  dst->setTo(0);
  cv::Mat v;
  cv::extractChannel(hsv_, v, 2);
  v.copyTo(*dst, mask_);
}

void BlobDetector::Detect(const cv::Mat& bgr, cv::Rect roi, std::vector<Blob>* out) {
  SAGITTA_CHECK(bgr.type() == CV_8UC3, "expected a BGR image");
  roi &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (roi.width < 3 || roi.height < 3) return;
  const bool white = options_.marker == MarkerKind::kWhite;
  if (white) {
    // min(B,G,R) > T  <=>  every channel > T: one vectorised inRange gives the binary image;
    // the min-channel intensity is computed only in each blob's small window below.
    const int lo = static_cast<int>(std::floor(options_.threshold)) + 1;
    cv::inRange(bgr(roi), cv::Scalar(lo, lo, lo), cv::Scalar(255, 255, 255), binary_);
  } else {
    ToIntensity(bgr, roi, &intensity_);
    cv::threshold(intensity_, binary_, 0.5, 255, cv::THRESH_BINARY);
  }
  contours_.clear();
  cv::findContours(binary_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (const auto& c : contours_) {
    const cv::Rect bb = cv::boundingRect(c);
    const double bb_area = static_cast<double>(bb.area());
    if (bb_area < options_.min_area_px || bb_area > 4.0 * options_.max_area_px) continue;
    Blob blob;
    if (white) {
      const int margin = std::max(3, std::max(bb.width, bb.height) / 2);
      cv::Rect win(bb.x - margin, bb.y - margin, bb.width + 2 * margin, bb.height + 2 * margin);
      win &= cv::Rect(0, 0, roi.width, roi.height);
      ToIntensity(bgr, win + roi.tl(), &intensity_);
      if (!Refine(intensity_, roi.tl() + win.tl(), bb - win.tl(), &blob)) continue;
    } else {
      if (!Refine(intensity_, roi.tl(), bb, &blob)) continue;
    }
    if (blob.area_px < options_.min_area_px || blob.area_px > options_.max_area_px) continue;
    if (blob.circularity < options_.min_circularity) continue;
    if (blob.contrast < options_.min_contrast) continue;
    blob.touches_roi_border = (bb.x <= 0 || bb.y <= 0 || bb.br().x >= roi.width ||
                               bb.br().y >= roi.height) &&
                              roi != cv::Rect(0, 0, bgr.cols, bgr.rows);
    out->push_back(blob);
  }
}

bool BlobDetector::Refine(const cv::Mat& intensity, cv::Point offset, const cv::Rect& bbox,
                          Blob* blob) {
  // A window around the blob with a margin for its blurred skirt.
  const int margin = std::max(3, std::max(bbox.width, bbox.height) / 2);
  cv::Rect win(bbox.x - margin, bbox.y - margin, bbox.width + 2 * margin,
               bbox.height + 2 * margin);
  win &= cv::Rect(0, 0, intensity.cols, intensity.rows);
  const cv::Mat w = intensity(win);

  // Background: median of the window border (robust to a neighbour reaching into it).
  std::vector<uchar> border;
  border.reserve(2 * (w.cols + w.rows));
  for (int x = 0; x < w.cols; ++x) {
    border.push_back(w.at<uchar>(0, x));
    border.push_back(w.at<uchar>(w.rows - 1, x));
  }
  for (int y = 1; y + 1 < w.rows; ++y) {
    border.push_back(w.at<uchar>(y, 0));
    border.push_back(w.at<uchar>(y, w.cols - 1));
  }
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  const double bg = border[border.size() / 2];
  double peak = 0.0;
  cv::minMaxLoc(intensity(bbox), nullptr, &peak);
  blob->contrast = peak - bg;
  if (blob->contrast <= 0.0) return false;
  const double t = options_.marker == MarkerKind::kWhite ? bg + 0.5 * (peak - bg) : 0.5;

  // The contour at level t that contains the detection's brightest part.
  cv::threshold(w, local_bin_, t, 255, cv::THRESH_BINARY);
  local_contours_.clear();
  cv::findContours(local_bin_, local_contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const cv::Point2f seed(static_cast<float>(bbox.x - win.x + bbox.width * 0.5),
                         static_cast<float>(bbox.y - win.y + bbox.height * 0.5));
  int best = -1;
  double best_d = 1e30;
  for (int i = 0; i < static_cast<int>(local_contours_.size()); ++i) {
    const double d = cv::pointPolygonTest(local_contours_[i], seed, true);
    if (d >= 0) { best = i; break; }
    if (-d < best_d) { best_d = -d; best = i; }
  }
  if (best < 0) return false;
  mask_.create(w.size(), CV_8UC1);
  mask_.setTo(0);
  cv::drawContours(mask_, local_contours_, best, cv::Scalar(255), cv::FILLED);

  double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = 0;
  double ax = 0, ay = 0;  // unweighted sums for the shape moments
  double axx = 0, ayy = 0, axy = 0;
  for (int y = 0; y < w.rows; ++y) {
    const uchar* m = mask_.ptr<uchar>(y);
    const uchar* p = w.ptr<uchar>(y);
    for (int x = 0; x < w.cols; ++x) {
      if (!m[x]) continue;
      const double v = std::max(0.0, p[x] - t);
      s += v;
      sx += v * x;
      sy += v * y;
      n += 1;
      ax += x;
      ay += y;
      axx += double(x) * x;
      ayy += double(y) * y;
      axy += double(x) * y;
    }
  }
  (void)sxx; (void)syy; (void)sxy;
  if (s <= 0.0 || n < 1) return false;
  blob->center = cv::Point2d(sx / s + win.x + offset.x, sy / s + win.y + offset.y);
  blob->area_px = n;
  blob->radius_px = std::sqrt(n / CV_PI);
  // Shape from the second moments of the region (robust for blobs of a few pixels, where a
  // perimeter-based circularity is dominated by pixelation). A pixel adds 1/12 per axis.
  const double mx = ax / n, my = ay / n;
  const double cxx = axx / n - mx * mx + 1.0 / 12, cyy = ayy / n - my * my + 1.0 / 12;
  const double cxy = axy / n - mx * my;
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l1 = tr / 2 + disc, l2 = std::max(1e-9, tr / 2 - disc);
  const double ratio = std::sqrt(l2 / l1);
  const double fill = n / (4.0 * CV_PI * std::sqrt(l1 * l2));  // 1 for a filled ellipse
  blob->circularity = ratio * std::min(fill, 1.0 / fill);
  blob->score = blob->circularity * std::min(1.0, blob->contrast / 100.0);
  // Sub-pixel boundary: from each boundary pixel (inside, above t) step outward along the
  // direction from the centroid to where the bilinear intensity crosses t.
  const std::vector<cv::Point>& c = local_contours_[best];
  const cv::Point2d cc(sx / s, sy / s);  // centroid in window coordinates
  auto sample = [&](double x, double y) {
    x = std::clamp(x, 0.0, w.cols - 1.001);
    y = std::clamp(y, 0.0, w.rows - 1.001);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    return (1 - fy) * ((1 - fx) * w.at<uchar>(y0, x0) + fx * w.at<uchar>(y0, x0 + 1)) +
           fy * ((1 - fx) * w.at<uchar>(y0 + 1, x0) + fx * w.at<uchar>(y0 + 1, x0 + 1));
  };
  blob->boundary.resize(c.size());
  double rsum = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const double dx = c[i].x - cc.x, dy = c[i].y - cc.y, d = std::hypot(dx, dy);
    double ex = c[i].x, ey = c[i].y;
    if (d > 1e-6) {
      const double ux = dx / d, uy = dy / d;
      double prev = sample(ex, ey);
      for (double step = 0.25; step <= 2.0; step += 0.25) {
        const double v = sample(c[i].x + ux * step, c[i].y + uy * step);
        if (v <= t) {
          const double f = prev > v ? (prev - t) / (prev - v) : 0.0;
          ex = c[i].x + ux * (step - 0.25 + 0.25 * f);
          ey = c[i].y + uy * (step - 0.25 + 0.25 * f);
          break;
        }
        prev = v;
      }
    }
    blob->boundary[i] = cv::Point2f(static_cast<float>(ex + win.x + offset.x),
                                    static_cast<float>(ey + win.y + offset.y));
    rsum += std::hypot(blob->boundary[i].x - blob->center.x, blob->boundary[i].y - blob->center.y);
  }
  blob->edge_radius_px = c.empty() ? 0.0 : rsum / c.size();
  return true;
}

cv::Point2d FitKnownRadius(const std::vector<cv::Point2f>& boundary, double radius,
                           cv::Point2d start) {
  if (boundary.size() < 8) return start;
  // While at least half of the disc is uncovered the arc spans >= 180 degrees, so the smallest
  // circle enclosing the boundary is (nearly) the marker's own circle: a start free of the
  // centroid's bias toward the uncovered side.
  cv::Point2f mc;
  float mr = 0;
  cv::minEnclosingCircle(boundary, mc, mr);
  cv::Point2d c(mc.x, mc.y);
  // Arc points: near the enclosing circle (its radius can fall short of `radius` by the blur
  // of the occluder's edge).
  const double band = std::min(radius, static_cast<double>(mr)) - 0.7;
  for (int iter = 0; iter < 20; ++iter) {
    double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0;
    int n = 0;
    for (const cv::Point2f& p : boundary) {
      const double dx = c.x - p.x, dy = c.y - p.y, d = std::hypot(dx, dy);
      if (d < band || d < 1e-9) continue;
      const double jx = dx / d, jy = dy / d, r = d - radius;
      a00 += jx * jx;
      a01 += jx * jy;
      a11 += jy * jy;
      b0 -= jx * r;
      b1 -= jy * r;
      ++n;
    }
    if (n < 8) return start;
    const double det = a00 * a11 - a01 * a01;
    if (std::abs(det) < 1e-9) return c;
    const double sx = (a11 * b0 - a01 * b1) / det, sy = (a00 * b1 - a01 * b0) / det;
    c.x += sx;
    c.y += sy;
    if (std::hypot(sx, sy) < 1e-4) break;
  }
  return c;
}

}  // namespace sagitta
