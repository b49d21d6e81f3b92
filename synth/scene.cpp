#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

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

// Body colours (BGR).
const cv::Vec3d kShirt(150, 95, 55), kPants(70, 55, 50), kSkin(95, 120, 165), kShoe(40, 38, 36),
    kHair(30, 35, 45);

}  // namespace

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
  // Distractor: a bright ball on a shelf behind the walkway, about marker size in the image.
  distractor_lab_ = {options.seed % 2 == 0 ? 1.7 : 3.2, 0.52, -0.6};
  const double r = 0.5 * 0.03 * camera.PixelsPerMetre(distractor_lab_);
  DrawBlurredDisc(background_, {camera.Project(distractor_lab_)}, r, 0.8, cv::Vec3b(240, 240, 240));
}

void SceneRenderer::AddNoise(cv::Mat& img, std::uint64_t stream) const {
  if (options_.noise_sigma <= 0) return;
  cv::RNG rng(options_.seed * 1000003ULL + stream * 7ULL + 12345ULL);
  cv::Mat noise(img.size(), CV_16SC(img.channels()));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
  cv::add(img, noise, img, cv::noArray(), img.type());
}

FrameTruth SceneRenderer::Render(const Walk& walk, double t, int frame_index, cv::Mat& out) const {
  background_.copyTo(out);
  const BodyPose pose = walk.PoseAt(t);
  // The near limbs' outlines follow the skin markers (the soft tissue they sit on moves with
  // them); the far leg is drawn on its skeleton (it has no markers).
  const auto& L = pose.landmark;
  auto lm = [&](Landmark l) { return L[LandmarkIndex(l)]; };
  const double far = 0.72;  // far side in shadow

  auto draw_arm = [&](const std::array<cv::Point3d, 4>& arm, double gain,
                      std::vector<std::vector<cv::Point>>* polys) {
    const std::vector<std::vector<cv::Point>> parts = {
        CapsuleOutline(camera_, arm[0], arm[1], 0.050, 0.042),
        CapsuleOutline(camera_, arm[1], arm[2], 0.040, 0.032),
        CapsuleOutline(camera_, arm[2], arm[3], 0.038, 0.030)};
    // Long sleeves (a shade darker than the trunk), bare hand.
    FillAA(out, parts[0], Shade(kShirt, gain * 0.85));
    FillAA(out, parts[1], Shade(kShirt, gain * 0.80));
    FillAA(out, parts[2], Shade(kSkin, gain));
    if (polys != nullptr) *polys = parts;
  };
  auto draw_leg = [&](const cv::Point3d& hip, const cv::Point3d& knee, const cv::Point3d& ankle,
                      const cv::Point3d& heel, const cv::Point3d& met, const cv::Point3d& toe, double gain) {
    FillAA(out, CapsuleOutline(camera_, hip, knee, 0.085, 0.055), Shade(kPants, gain));
    FillAA(out, CapsuleOutline(camera_, knee, ankle, 0.052, 0.036), Shade(kPants, gain * 0.95));
    FillAA(out, CapsuleOutline(camera_, ankle, heel, 0.04, 0.035), Shade(kShoe, gain));
    FillAA(out, CapsuleOutline(camera_, heel, met, 0.035, 0.03), Shade(kShoe, gain));
    FillAA(out, CapsuleOutline(camera_, met, toe, 0.03, 0.022), Shade(kShoe, gain));
  };

  // Back to front.
  draw_arm(pose.far_arm, far, nullptr);
  const auto& fl = pose.far_leg;
  draw_leg(fl[0], fl[1], fl[2], fl[3], fl[4], fl[5], far);
  if (!options_.occlusion) draw_arm(pose.near_arm, 0.9, nullptr);
  const cv::Point3d sh = lm(Landmark::kShoulder), tr = lm(Landmark::kTrochanter);
  FillAA(out, CapsuleOutline(camera_, pose.head, pose.head, 0.0, 0.10), Shade(kSkin, 0.95));
  const cv::Point3d hair = pose.head + cv::Point3d(-0.03 * walk.Mirror(), 0.035, 0);
  FillAA(out, CapsuleOutline(camera_, hair, hair, 0.0, 0.075), Shade(kHair, 1.0));
  FillAA(out, CapsuleOutline(camera_, tr + cv::Point3d(0, 0.05, 0), sh + cv::Point3d(0, -0.03, 0), 0.125, 0.115),
         Shade(kShirt, 1.0));
  FillAA(out, CapsuleOutline(camera_, tr, tr + 0.35 * (sh - tr), 0.11, 0.12), Shade(kPants, 1.05));
  draw_leg(tr, lm(Landmark::kCondyle), lm(Landmark::kMalleolus), lm(Landmark::kHeel), lm(Landmark::kMetatarsal),
           pose.toe, 1.0);

  // Markers: centres over the exposure for motion blur; truth at the frame time.
  FrameTruth truth;
  const int ns = options_.exposure_s > 0 ? std::max(1, options_.motion_samples) : 1;
  std::array<std::vector<cv::Point2d>, kNumLandmarks> samples;
  {
    std::vector<cv::Point3d> pts;
    for (int s = 0; s < ns; ++s) {
      const double ts = ns == 1 ? t : t + options_.exposure_s * (double(s) / (ns - 1) - 0.5);
      for (const auto l : kAllLandmarks) pts.push_back(walk.Landmark(l, ts));
    }
    std::vector<cv::Point3d> now(L.begin(), L.end());
    const auto px_now = camera_.Project(now);
    const auto px = camera_.Project(pts);
    for (int i = 0; i < kNumLandmarks; ++i) {
      truth.px[i] = px_now[i];
      truth.radius_px[i] = 0.5 * options_.marker_diameter_m * camera_.PixelsPerMetre(L[i]);
      for (int s = 0; s < ns; ++s) samples[i].push_back(px[s * kNumLandmarks + i]);
    }
  }
  const int shoulder = LandmarkIndex(Landmark::kShoulder);
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (i == shoulder) continue;
    DrawBlurredDisc(out, samples[i], truth.radius_px[i], options_.marker_blur_px, options_.marker_bgr);
  }
  std::vector<std::vector<cv::Point>> arm_polys;
  if (options_.occlusion) draw_arm(pose.near_arm, 1.0, &arm_polys);
  DrawBlurredDisc(out, samples[shoulder], truth.radius_px[shoulder], options_.marker_blur_px, options_.marker_bgr);

  for (int i = 0; i < kNumLandmarks; ++i) {
    const std::vector<std::vector<cv::Point>> none;
    CoverFractions(truth.px[i], truth.radius_px[i], i == shoulder ? none : arm_polys, camera_.width,
                   camera_.height, truth.covered[i], truth.arm_covered[i]);
    truth.visible[i] = truth.covered[i] <= options_.hidden_fraction;
  }
  AddNoise(out, static_cast<std::uint64_t>(frame_index));
  return truth;
}

}  // namespace sagitta::synth
