#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta::synth {
namespace {

// A smooth random texture in [0, 1], sampled with wrap-around (bilinear).
class NoiseTexture {
 public:
  NoiseTexture(std::uint64_t seed, double blur) : tex_(kSize, kSize, CV_32F) {
    cv::RNG rng(seed);
    rng.fill(tex_, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(tex_, tex_, cv::Size(0, 0), blur);
    cv::normalize(tex_, tex_, 0.0, 1.0, cv::NORM_MINMAX);
  }
  double operator()(double u, double v) const {
    u = u - std::floor(u / kSize) * kSize;
    v = v - std::floor(v / kSize) * kSize;
    const int u0 = static_cast<int>(u), v0 = static_cast<int>(v);
    const double fu = u - u0, fv = v - v0;
    const int u1 = (u0 + 1) % kSize, v1 = (v0 + 1) % kSize;
    const float* r0 = tex_.ptr<float>(v0 % kSize);
    const float* r1 = tex_.ptr<float>(v1);
    return (1 - fv) * ((1 - fu) * r0[u0 % kSize] + fu * r0[u1]) + fv * ((1 - fu) * r1[u0 % kSize] + fu * r1[u1]);
  }

 private:
  static constexpr int kSize = 256;
  cv::Mat tex_;
};

cv::Vec3b Shade(const cv::Vec3d& bgr, double gain) {
  return cv::Vec3b(cv::saturate_cast<uchar>(bgr[0] * gain), cv::saturate_cast<uchar>(bgr[1] * gain),
                   cv::saturate_cast<uchar>(bgr[2] * gain));
}

// Outline of a tapered capsule from a (radius ra) to b (radius rb) in the plane z = a.z, in lab
// coordinates, projected into the image. Returns fixed-point points (4 fractional bits).
constexpr int kShift = 4;
std::vector<cv::Point> CapsuleOutline(const CameraModel& cam, const cv::Point3d& a, const cv::Point3d& b,
                                      double ra, double rb) {
  cv::Point2d d(b.x - a.x, b.y - a.y);
  double len = std::hypot(d.x, d.y);
  if (len < 1e-9) {
    d = {1.0, 0.0};
    len = 0.0;
  } else {
    d *= 1.0 / len;
  }
  const double base = std::atan2(d.y, d.x);
  std::vector<cv::Point3d> pts;
  constexpr int kArc = 10;
  for (int i = 0; i <= kArc; ++i) {  // around b: from +normal through +d to -normal
    const double ang = base + std::numbers::pi / 2 - std::numbers::pi * i / kArc;
    pts.emplace_back(b.x + rb * std::cos(ang), b.y + rb * std::sin(ang), a.z);
  }
  for (int i = 0; i <= kArc; ++i) {  // around a: from -normal through -d to +normal
    const double ang = base - std::numbers::pi / 2 - std::numbers::pi * i / kArc;
    pts.emplace_back(a.x + ra * std::cos(ang), a.y + ra * std::sin(ang), a.z);
  }
  const std::vector<cv::Point2d> px = cam.Project(pts);
  std::vector<cv::Point> out;
  out.reserve(px.size());
  for (const auto& p : px) out.emplace_back(cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift)));
  return out;
}

void FillAA(cv::Mat& img, const std::vector<cv::Point>& poly, const cv::Vec3b& bgr) {
  const std::vector<std::vector<cv::Point>> polys{poly};
  cv::fillPoly(img, polys, cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::LINE_AA, kShift);
}

// Fraction of the disc (c, r) covered by the union of `polys` (fixed point) or outside the
// image; supersampled 4x4 per pixel.
void CoverFractions(const cv::Point2d& c, double r, const std::vector<std::vector<cv::Point>>& polys,
                    int width, int height, double& covered, double& by_polys) {
  std::vector<std::vector<cv::Point2f>> fpolys;
  for (const auto& p : polys) {
    std::vector<cv::Point2f> f;
    for (const auto& q : p) f.emplace_back(q.x / float(1 << kShift), q.y / float(1 << kShift));
    fpolys.push_back(std::move(f));
  }
  int inside = 0, hidden = 0, hidden_poly = 0;
  constexpr int kSub = 4;
  const double step = 1.0 / kSub;
  for (double y = std::floor(c.y - r) - 0.5 + step / 2; y < c.y + r + 1; y += step) {
    for (double x = std::floor(c.x - r) - 0.5 + step / 2; x < c.x + r + 1; x += step) {
      if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) > r * r) continue;
      ++inside;
      bool in_poly = false;
      for (const auto& f : fpolys) {
        if (cv::pointPolygonTest(f, cv::Point2f(float(x), float(y)), false) >= 0) {
          in_poly = true;
          break;
        }
      }
      const bool off = x < -0.5 || y < -0.5 || x > width - 0.5 || y > height - 0.5;
      if (in_poly) ++hidden_poly;
      if (in_poly || off) ++hidden;
    }
  }
  covered = inside > 0 ? double(hidden) / inside : 1.0;
  by_polys = inside > 0 ? double(hidden_poly) / inside : 0.0;
}

cv::Vec3b Gained(const cv::Vec3b& bgr, const SceneOptions& o) {
  if (o.gain == 1.0 && o.white_balance_bgr == cv::Vec3d(1.0, 1.0, 1.0)) return bgr;
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) out[c] = cv::saturate_cast<uchar>(bgr[c] * o.gain * o.white_balance_bgr[c]);
  return out;
}

cv::Vec3d GainedD(const cv::Vec3d& bgr, const SceneOptions& o) {
  if (o.gain == 1.0 && o.white_balance_bgr == cv::Vec3d(1.0, 1.0, 1.0)) return bgr;
  return {bgr[0] * o.gain * o.white_balance_bgr[0], bgr[1] * o.gain * o.white_balance_bgr[1],
          bgr[2] * o.gain * o.white_balance_bgr[2]};
}

}  // namespace

const char* DistractorKindName(Distractor::Kind k) {
  switch (k) {
    case Distractor::Kind::kLamp: return "lamp";
    case Distractor::Kind::kSticker: return "sticker";
    case Distractor::Kind::kStrip: return "strip";
  }
  return "?";
}

void DrawMarkerDisc(cv::Mat& img, const std::vector<cv::Point2d>& centres, double radius_px, double blur_px,
                    const cv::Vec3b& bgr, MarkerLook look) {
  if (look == MarkerLook::kFlat) {
    DrawBlurredDisc(img, centres, radius_px, blur_px, bgr);
    return;
  }
  SAGITTA_CHECK(!centres.empty() && radius_px > 0 && img.type() == CV_8UC3);
  const double sigma = std::sqrt(blur_px * blur_px + 1.0 / 12.0);
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  // Matte: a Lambertian sphere lit from the camera: brightness cos(angle) = sqrt(1 - (d/r)^2),
  // floored (ambient light). Retro: a glow of 1.6 r reach around a saturated core.
  const double glow_sigma = 0.45 * radius_px + 0.5;
  const double glow_amp = look == MarkerLook::kRetro ? 0.45 : 0.0;
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& c : centres) {
    xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x);
    ymin = std::min(ymin, c.y), ymax = std::max(ymax, c.y);
  }
  const double reach = radius_px + 4.0 * std::max(sigma, glow_amp > 0 ? glow_sigma : 0.0) + 1.0;
  const int x0 = std::max(0, int(std::floor(xmin - reach))), x1 = std::min(img.cols - 1, int(std::ceil(xmax + reach)));
  const int y0 = std::max(0, int(std::floor(ymin - reach))), y1 = std::min(img.rows - 1, int(std::ceil(ymax + reach)));
  const double inv_n = 1.0 / static_cast<double>(centres.size());
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      double a = 0.0, lit = 0.0, glow = 0.0;
      for (const auto& c : centres) {
        const double d = std::hypot(x - c.x, y - c.y);
        const double cov = 0.5 * std::erfc((d - radius_px) * k);
        a += cov;
        if (look == MarkerLook::kMatte) {
          const double q = std::min(1.0, d / radius_px);
          lit += cov * (0.35 + 0.65 * std::sqrt(1.0 - q * q));
        } else {
          lit += cov;
          const double out = std::max(0.0, d - radius_px);
          glow += glow_amp * std::exp(-0.5 * out * out / (glow_sigma * glow_sigma));
        }
      }
      a *= inv_n;
      lit *= inv_n;
      glow *= inv_n;
      if (a < 1e-4 && glow < 1e-3) continue;
      cv::Vec3b& p = row[x];
      for (int ch = 0; ch < 3; ++ch) {
        double v = p[ch] * (1.0 - a) + bgr[ch] * lit;
        if (bgr[ch] > v) v += (bgr[ch] - v) * std::min(1.0, glow) * (1.0 - a);
        p[ch] = cv::saturate_cast<uchar>(v);
      }
    }
  }
}

void DrawBlurredDisc(cv::Mat& img, const std::vector<cv::Point2d>& centres, double radius_px, double blur_px,
                     const cv::Vec3b& bgr) {
  SAGITTA_CHECK(!centres.empty() && radius_px > 0 && img.type() == CV_8UC3);
  // Edge profile: disc convolved with the optical blur and the pixel footprint (box of width 1,
  // sigma 1/sqrt(12)), approximated by one Gaussian.
  const double sigma = std::sqrt(blur_px * blur_px + 1.0 / 12.0);
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& c : centres) {
    xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x);
    ymin = std::min(ymin, c.y), ymax = std::max(ymax, c.y);
  }
  const double reach = radius_px + 4.0 * sigma + 1.0;
  const int x0 = std::max(0, int(std::floor(xmin - reach))), x1 = std::min(img.cols - 1, int(std::ceil(xmax + reach)));
  const int y0 = std::max(0, int(std::floor(ymin - reach))), y1 = std::min(img.rows - 1, int(std::ceil(ymax + reach)));
  const double inv_n = 1.0 / static_cast<double>(centres.size());
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      double a = 0.0;
      for (const auto& c : centres) {
        const double d = std::hypot(x - c.x, y - c.y);
        a += 0.5 * std::erfc((d - radius_px) * k);
      }
      a *= inv_n;
      if (a < 1e-4) continue;
      cv::Vec3b& p = row[x];
      for (int ch = 0; ch < 3; ++ch) p[ch] = cv::saturate_cast<uchar>(p[ch] * (1.0 - a) + bgr[ch] * a);
    }
  }
}

SceneRenderer::SceneRenderer(const CameraModel& camera, const cv::Mat& ray_map, const SceneOptions& options)
    : camera_(camera), options_(options) {
  SAGITTA_CHECK(ray_map.rows == camera.height && ray_map.cols == camera.width && ray_map.type() == CV_64FC2);
  const NoiseTexture fine(options.seed * 7919 + 1, 1.5), coarse(options.seed * 7919 + 2, 6.0);
  const cv::Matx33d rt = camera.R().t();
  const cv::Vec3d c = camera.CentreLab();
  constexpr double kWallZ = -2.5;
  background_.create(camera.height, camera.width, CV_8UC3);
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      const cv::Vec2d* rays = ray_map.ptr<cv::Vec2d>(v);
      cv::Vec3b* row = background_.ptr<cv::Vec3b>(v);
      for (int u = 0; u < camera.width; ++u) {
        const cv::Vec3d dir = rt * cv::Vec3d(rays[u][0], rays[u][1], 1.0);
        cv::Vec3b colour(0, 0, 0);
        const double tw = dir[2] < 0 ? (kWallZ - c[2]) / dir[2] : -1.0;
        const cv::Vec3d pw = c + tw * dir;
        if (tw > 0 && pw[1] >= 0.0) {
          // Back wall: plaster with stains, two posters, a door, a skirting board.
          const double x = pw[0], y = pw[1];
          const double n = 0.75 + 0.2 * coarse(x * 40, y * 40) + 0.1 * fine(x * 300, y * 300);
          cv::Vec3d base(185, 195, 200);
          if (y < 0.12) base = {85, 90, 100};
          else if (x > 0.3 && x < 1.1 && y > 1.15 && y < 1.95) base = {60, 110, 170};   // poster
          else if (x > 3.6 && x < 4.1 && y > 1.0 && y < 1.7) base = {150, 120, 70};     // poster
          else if (x > 5.2 && x < 6.1 && y < 2.1) base = {70, 90, 110};                 // door
          else if (x < -0.6 && x > -1.4 && y < 2.1) base = {70, 90, 110};               // door
          colour = Shade(base, n);
        } else if (dir[1] < 0) {
          const double tf = -c[1] / dir[1];
          const cv::Vec3d pf = c + tf * dir;
          const double x = pf[0], z = pf[2];
          if (z > 0.40 && z < 0.45) {
            colour = Shade({232, 236, 238}, 0.97 + 0.03 * fine(x * 200, z * 200));  // tape stripe
          } else {
            const double plank = std::floor(z / 0.18);
            const double fz = z / 0.18 - plank;
            const double grain = fine(x * 60 + plank * 37, z * 400) * 0.25 + coarse(x * 20, plank * 11) * 0.25;
            double g = 0.65 + grain;
            if (fz < 0.04) g *= 0.6;  // seams between planks
            colour = Shade({95, 125, 150}, g);
          }
        } else {
          colour = Shade({200, 200, 200}, 1.0);  // ceiling (not normally in view)
        }
        row[u] = colour;
      }
    }
  });
  // Defocus of the background (it is 2-7 m away), which also antialiases its edges.
  cv::GaussianBlur(background_, background_, cv::Size(0, 0), 0.9);
  if (options.gain != 1.0 || options.white_balance_bgr != cv::Vec3d(1.0, 1.0, 1.0)) {
    const cv::Scalar m(options.gain * options.white_balance_bgr[0], options.gain * options.white_balance_bgr[1],
                       options.gain * options.white_balance_bgr[2]);
    cv::multiply(background_, m, background_);
  }
  // Distractor: a bright ball on a shelf behind the walkway, about marker size in the image.
  distractor_lab_ = {options.seed % 2 == 0 ? 1.7 : 3.2, 0.52, -0.6};
  if (options.distractor_ball) {
    const double r = 0.5 * 0.03 * camera.PixelsPerMetre(distractor_lab_);
    DrawBlurredDisc(background_, {camera.Project(distractor_lab_)}, r, 0.8, Gained(cv::Vec3b(240, 240, 240), options));
  }
  for (const Distractor& d : options.distractors) {
    const cv::Vec3b c = Gained(d.bgr, options);
    if (d.kind == Distractor::Kind::kStrip) {
      const std::vector<cv::Point3d> corners = {d.lab + cv::Point3d(-0.5 * d.length_m, -0.5 * d.size_m, 0),
                                                d.lab + cv::Point3d(0.5 * d.length_m, -0.5 * d.size_m, 0),
                                                d.lab + cv::Point3d(0.5 * d.length_m, 0.5 * d.size_m, 0),
                                                d.lab + cv::Point3d(-0.5 * d.length_m, 0.5 * d.size_m, 0)};
      std::vector<cv::Point> poly;
      for (const auto& q : camera.Project(corners)) poly.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
      FillAA(background_, poly, c);
      continue;
    }
    const double r = 0.5 * d.size_m * camera.PixelsPerMetre(d.lab);
    const cv::Point2d at = camera.Project(d.lab);
    if (d.kind == Distractor::Kind::kLamp) {
      DrawMarkerDisc(background_, {at}, r, 1.0, c, MarkerLook::kRetro);
    } else {
      DrawBlurredDisc(background_, {at}, r, 0.8, c);
    }
  }
}

void SceneRenderer::AddNoise(cv::Mat& img, std::uint64_t stream) const {
  if (options_.noise_sigma <= 0) return;
  cv::RNG rng(options_.seed * 1000003ULL + stream * 7ULL + 12345ULL);
  cv::Mat noise(img.size(), CV_16SC(img.channels()));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
  cv::add(img, noise, img, cv::noArray(), img.type());
}

std::array<cv::Point3d, kNumExtraMarkers> ExtraMarkerPositions(const std::array<cv::Point3d, kNumLandmarks>& L,
                                                                double mirror, double body_scale) {
  const cv::Point3d tr = L[LandmarkIndex(Landmark::kTrochanter)], co = L[LandmarkIndex(Landmark::kCondyle)];
  const cv::Point3d ma = L[LandmarkIndex(Landmark::kMalleolus)];
  return {tr + cv::Point3d(0.09 * body_scale * mirror, 0.07 * body_scale, 0.0), 0.5 * (tr + co), 0.5 * (co + ma)};
}

std::vector<std::vector<cv::Point>> SceneRenderer::DrawBody(
    const BodyPose& pose, double mirror, cv::Mat& out, const std::array<std::vector<cv::Point2d>, kNumLandmarks>* markers,
    const std::array<double, kNumLandmarks>& radius, bool passer,
    const std::array<std::vector<cv::Point2d>, kNumExtraMarkers>* extras,
    const std::array<double, kNumExtraMarkers>& extra_radius) const {
  // The near limbs' outlines follow the skin markers (the soft tissue they sit on moves with
  // them); the far leg is drawn on its skeleton (it has no markers).
  const auto& L = pose.landmark;
  auto lm = [&](Landmark l) { return L[LandmarkIndex(l)]; };
  const double far = 0.72;  // far side in shadow
  const SceneOptions& o = options_;
  const double sz = passer ? o.passer_scale : o.body_scale;
  const cv::Vec3d shirt = GainedD(passer ? o.passer_shirt_bgr : o.shirt_bgr, o);
  const cv::Vec3d pants = GainedD(passer ? o.passer_pants_bgr : o.pants_bgr, o);
  const cv::Vec3d skin = GainedD(o.skin_bgr, o), shoe = GainedD(o.shoe_bgr, o), hair = GainedD(o.hair_bgr, o);

  auto draw_arm = [&](const std::array<cv::Point3d, 4>& arm, double gain,
                      std::vector<std::vector<cv::Point>>* polys) {
    const std::vector<std::vector<cv::Point>> parts = {
        CapsuleOutline(camera_, arm[0], arm[1], sz * 0.050, sz * 0.042),
        CapsuleOutline(camera_, arm[1], arm[2], sz * 0.040, sz * 0.032),
        CapsuleOutline(camera_, arm[2], arm[3], sz * 0.038, sz * 0.030)};
    // Long sleeves (a shade darker than the trunk), bare hand.
    FillAA(out, parts[0], Shade(shirt, gain * 0.85));
    FillAA(out, parts[1], Shade(shirt, gain * 0.80));
    FillAA(out, parts[2], Shade(skin, gain));
    if (polys != nullptr) *polys = parts;
  };
  auto draw_leg = [&](const cv::Point3d& hip, const cv::Point3d& knee, const cv::Point3d& ankle,
                      const cv::Point3d& heel, const cv::Point3d& met, const cv::Point3d& toe, double gain) {
    FillAA(out, CapsuleOutline(camera_, hip, knee, sz * 0.085, sz * 0.055), Shade(pants, gain));
    FillAA(out, CapsuleOutline(camera_, knee, ankle, sz * 0.052, sz * 0.036), Shade(pants, gain * 0.95));
    FillAA(out, CapsuleOutline(camera_, ankle, heel, sz * 0.04, sz * 0.035), Shade(shoe, gain));
    FillAA(out, CapsuleOutline(camera_, heel, met, sz * 0.035, sz * 0.03), Shade(shoe, gain));
    FillAA(out, CapsuleOutline(camera_, met, toe, sz * 0.03, sz * 0.022), Shade(shoe, gain));
  };

  // Back to front.
  const bool occlusion = o.occlusion || passer;
  draw_arm(pose.far_arm, far, nullptr);
  const auto& fl = pose.far_leg;
  draw_leg(fl[0], fl[1], fl[2], fl[3], fl[4], fl[5], far);
  if (!occlusion) draw_arm(pose.near_arm, 0.9, nullptr);
  const cv::Point3d sh = lm(Landmark::kShoulder), tr = lm(Landmark::kTrochanter);
  FillAA(out, CapsuleOutline(camera_, pose.head, pose.head, 0.0, sz * 0.10), Shade(skin, 0.95));
  const cv::Point3d hair_at = pose.head + cv::Point3d(-0.03 * sz * mirror, 0.035 * sz, 0);
  FillAA(out, CapsuleOutline(camera_, hair_at, hair_at, 0.0, sz * 0.075), Shade(hair, 1.0));
  FillAA(out, CapsuleOutline(camera_, tr + cv::Point3d(0, 0.05 * sz, 0), sh + cv::Point3d(0, -0.03 * sz, 0), sz * 0.125, sz * 0.115),
         Shade(shirt, 1.0));
  FillAA(out, CapsuleOutline(camera_, tr, tr + 0.35 * (sh - tr), sz * 0.11, sz * 0.12), Shade(pants, 1.05));
  draw_leg(tr, lm(Landmark::kCondyle), lm(Landmark::kMalleolus), lm(Landmark::kHeel), lm(Landmark::kMetatarsal),
           pose.toe, 1.0);
  const int shoulder = LandmarkIndex(Landmark::kShoulder);
  const cv::Vec3b marker = Gained(o.marker_bgr, o);
  if (markers != nullptr) {
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (i == shoulder || (*markers)[i].empty() || !o.landmarks[i]) continue;
      DrawMarkerDisc(out, (*markers)[i], radius[i], o.marker_blur_px, marker, o.marker_look);
    }
  }
  if (extras != nullptr) {
    for (int e = 0; e < kNumExtraMarkers; ++e)
      if (!(*extras)[e].empty()) DrawMarkerDisc(out, (*extras)[e], extra_radius[e], o.marker_blur_px, marker, o.marker_look);
  }
  std::vector<std::vector<cv::Point>> arm_polys;
  if (occlusion) draw_arm(pose.near_arm, 1.0, &arm_polys);
  if (markers != nullptr && !(*markers)[shoulder].empty() && o.landmarks[shoulder]) {
    DrawMarkerDisc(out, (*markers)[shoulder], radius[shoulder], o.marker_blur_px, marker, o.marker_look);
  }
  return arm_polys;
}

namespace {
BodyPose ShiftZ(BodyPose p, double dz) {
  auto sh = [dz](cv::Point3d& q) { q.z += dz; };
  for (auto& q : p.landmark) sh(q);
  for (auto& q : p.bone) sh(q);
  sh(p.rib), sh(p.toe), sh(p.head);
  for (auto& q : p.far_leg) sh(q);
  for (auto& q : p.near_arm) sh(q);
  for (auto& q : p.far_arm) sh(q);
  return p;
}

void Extend(cv::Rect2d& box, const cv::Point2d& p) {
  if (box.width < 0) {
    box = cv::Rect2d(p.x, p.y, 0, 0);
    return;
  }
  const double x0 = std::min(box.x, p.x), y0 = std::min(box.y, p.y);
  const double x1 = std::max(box.x + box.width, p.x), y1 = std::max(box.y + box.height, p.y);
  box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
}

std::vector<cv::Point3d> PosePoints(const BodyPose& p) {
  std::vector<cv::Point3d> v(p.landmark.begin(), p.landmark.end());
  v.insert(v.end(), p.far_leg.begin(), p.far_leg.end());
  v.insert(v.end(), p.near_arm.begin(), p.near_arm.end());
  v.insert(v.end(), p.far_arm.begin(), p.far_arm.end());
  v.push_back(p.head);
  v.push_back(p.toe);
  return v;
}
}  // namespace

FrameTruth SceneRenderer::Render(const Walk& walk, double t, int frame_index, cv::Mat& out, const Walk* passer) const {
  background_.copyTo(out);
  const BodyPose pose = walk.PoseAt(t);
  const auto& L = pose.landmark;
  FrameTruth truth;
  std::array<bool, kNumLandmarks> off_image{};
  {
    std::vector<cv::Point3d> now(L.begin(), L.end());
    const auto px_now = camera_.Project(now);
    for (int i = 0; i < kNumLandmarks; ++i) {
      truth.px[i] = px_now[i];
      truth.radius_px[i] = 0.5 * options_.marker_diameter_m * camera_.PixelsPerMetre(L[i]);
      // Far outside the image the lens polynomial magnifies without bound (no real lens sees
      // there): such a marker is neither drawn nor measured (hidden, covered 1).
      const double m = 40.0;
      off_image[i] = !(truth.px[i].x > -m && truth.px[i].y > -m && truth.px[i].x < camera_.width + m &&
                       truth.px[i].y < camera_.height + m);
    }
    if (options_.exposure_s > 0) {
      std::vector<cv::Point3d> ends;
      for (const auto l : kAllLandmarks) ends.push_back(walk.Landmark(l, t - 0.5 * options_.exposure_s));
      for (const auto l : kAllLandmarks) ends.push_back(walk.Landmark(l, t + 0.5 * options_.exposure_s));
      const auto pe = camera_.Project(ends);
      for (int i = 0; i < kNumLandmarks; ++i) truth.streak_px[i] = cv::norm(pe[kNumLandmarks + i] - pe[i]);
    }
  }
  // The extra markers' image centres at n sub-exposure times over [a, b], and their radii.
  std::array<double, kNumExtraMarkers> extra_radius{};
  if (options_.extra_markers) {
    const auto e = ExtraMarkerPositions(L, walk.Mirror(), options_.body_scale);
    for (int k = 0; k < kNumExtraMarkers; ++k)
      extra_radius[k] = 0.5 * options_.marker_diameter_m * camera_.PixelsPerMetre(e[k]);
  }
  auto extra_samples = [&](double a, double b, int ns) {
    std::array<std::vector<cv::Point2d>, kNumExtraMarkers> samples;
    if (!options_.extra_markers) return samples;
    std::vector<cv::Point3d> pts;
    for (int s = 0; s < ns; ++s) {
      const double ts = ns == 1 ? 0.5 * (a + b) : a + (b - a) * double(s) / (ns - 1);
      std::array<cv::Point3d, kNumLandmarks> at;
      for (const auto l : kAllLandmarks) at[LandmarkIndex(l)] = walk.Landmark(l, ts);
      for (const cv::Point3d& q : ExtraMarkerPositions(at, walk.Mirror(), options_.body_scale)) pts.push_back(q);
    }
    const auto px = camera_.Project(pts);
    for (int k = 0; k < kNumExtraMarkers; ++k) {
      for (int s = 0; s < ns; ++s) samples[k].push_back(px[s * kNumExtraMarkers + k]);
      const cv::Point2d c = samples[k][ns / 2];
      if (!(c.x > -40 && c.y > -40 && c.x < camera_.width + 40 && c.y < camera_.height + 40)) samples[k].clear();
    }
    return samples;
  };
  // Marker image centres at n sub-exposure times over [a, b] (the classic: 7 over the exposure).
  auto marker_samples = [&](double a, double b, int ns) {
    std::array<std::vector<cv::Point2d>, kNumLandmarks> samples;
    std::vector<cv::Point3d> pts;
    for (int s = 0; s < ns; ++s) {
      const double ts = ns == 1 ? 0.5 * (a + b) : a + (b - a) * double(s) / (ns - 1);
      for (const auto l : kAllLandmarks) pts.push_back(walk.Landmark(l, ts));
    }
    const auto px = camera_.Project(pts);
    for (int i = 0; i < kNumLandmarks; ++i)
      for (int s = 0; s < ns && !off_image[i]; ++s) samples[i].push_back(px[s * kNumLandmarks + i]);
    return samples;
  };

  std::vector<std::vector<cv::Point>> arm_polys;
  if (!options_.whole_frame_blur || options_.exposure_s <= 0) {
    if (passer != nullptr) DrawBody(ShiftZ(passer->PoseAt(t), options_.passer_z_m), passer->Mirror(), out, nullptr, truth.radius_px, true);
    const int ns = options_.exposure_s > 0 ? std::max(1, options_.motion_samples) : 1;
    const auto samples = marker_samples(t - 0.5 * options_.exposure_s, t + 0.5 * options_.exposure_s, ns);
    const auto extras = extra_samples(t - 0.5 * options_.exposure_s, t + 0.5 * options_.exposure_s, ns);
    arm_polys = DrawBody(pose, walk.Mirror(), out, &samples, truth.radius_px, false, &extras, extra_radius);
  } else {
    // Whole-frame motion blur: average sub-frame renders over the exposure, centred on t, in the
    // box the bodies sweep (the rest of the frame is static background).
    const double e = options_.exposure_s;
    const BodyPose p0 = walk.PoseAt(t - 0.5 * e), p1 = walk.PoseAt(t + 0.5 * e);
    const auto a0 = camera_.Project(PosePoints(p0)), a1 = camera_.Project(PosePoints(p1));
    double motion = 0.0;
    cv::Rect2d box(0, 0, -1, -1);
    for (std::size_t i = 0; i < a0.size(); ++i) {
      motion = std::max(motion, cv::norm(a1[i] - a0[i]));
      Extend(box, a0[i]);
      Extend(box, a1[i]);
    }
    std::optional<BodyPose> q0, q1;
    if (passer != nullptr) {
      q0 = ShiftZ(passer->PoseAt(t - 0.5 * e), options_.passer_z_m);
      q1 = ShiftZ(passer->PoseAt(t + 0.5 * e), options_.passer_z_m);
      const auto b0 = camera_.Project(PosePoints(*q0)), b1 = camera_.Project(PosePoints(*q1));
      for (std::size_t i = 0; i < b0.size(); ++i) {
        motion = std::max(motion, cv::norm(b1[i] - b0[i]));
        Extend(box, b0[i]);
        Extend(box, b1[i]);
      }
    }
    const double margin = 0.2 * std::max(options_.body_scale, options_.passer_scale) *
                              camera_.PixelsPerMetre(L[LandmarkIndex(Landmark::kTrochanter)]) + 8.0;
    const cv::Rect roi = cv::Rect(cvFloor(box.x - margin), cvFloor(box.y - margin), cvCeil(box.width + 2 * margin),
                                  cvCeil(box.height + 2 * margin)) & cv::Rect(0, 0, out.cols, out.rows);
    // Sub-frames: one per ~2 px of the fastest body point's travel (1..12); within each, the
    // markers are swept analytically with a centre every <= 0.5 px.
    const int nsub = std::clamp(static_cast<int>(std::ceil(motion / 2.0)), 1, 12);
    double streak = 0.0;
    for (double v : truth.streak_px) streak = std::max(streak, v);
    const int nm = std::clamp(static_cast<int>(std::ceil(streak / nsub / 0.5)) + 1, 2, 64);
    cv::Mat acc;
    if (!roi.empty()) acc = cv::Mat::zeros(roi.size(), CV_32FC3);
    for (int k = 0; k < nsub; ++k) {
      const double ta = t - 0.5 * e + e * k / nsub, tb = ta + e / nsub, tm = 0.5 * (ta + tb);
      if (!roi.empty() && k > 0) background_(roi).copyTo(out(roi));
      if (passer != nullptr) DrawBody(ShiftZ(passer->PoseAt(tm), options_.passer_z_m), passer->Mirror(), out, nullptr, truth.radius_px, true);
      const auto samples = marker_samples(ta, tb, nm);
      const auto extras = extra_samples(ta, tb, nm);
      DrawBody(walk.PoseAt(tm), walk.Mirror(), out, &samples, truth.radius_px, false, &extras, extra_radius);
      if (!roi.empty()) cv::accumulate(out(roi), acc);
    }
    if (!roi.empty()) acc.convertTo(out(roi), CV_8UC3, 1.0 / nsub);
    // Truth occlusion: the arm polygons at the frame time t.
    arm_polys.clear();
    if (options_.occlusion) {
      const auto& arm = pose.near_arm;
      const double sz = options_.body_scale;
      arm_polys = {CapsuleOutline(camera_, arm[0], arm[1], sz * 0.050, sz * 0.042),
                   CapsuleOutline(camera_, arm[1], arm[2], sz * 0.040, sz * 0.032),
                   CapsuleOutline(camera_, arm[2], arm[3], sz * 0.038, sz * 0.030)};
    }
  }

  const int shoulder = LandmarkIndex(Landmark::kShoulder);
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (off_image[i]) {
      truth.covered[i] = 1.0;
      truth.arm_covered[i] = 0.0;
      truth.visible[i] = false;
      continue;
    }
    const std::vector<std::vector<cv::Point>> none;
    CoverFractions(truth.px[i], truth.radius_px[i], i == shoulder ? none : arm_polys, camera_.width,
                   camera_.height, truth.covered[i], truth.arm_covered[i]);
    truth.visible[i] = truth.covered[i] <= options_.hidden_fraction;
  }
  AddNoise(out, static_cast<std::uint64_t>(frame_index));
  return truth;
}

}  // namespace sagitta::synth
