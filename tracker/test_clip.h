// Test-only: renders small clips of bright discs with exactly known centres (a stick "walker",
// distractors, occluders), so detection and tracking can be checked against ground truth without
// the full synthetic renderer. Header-only; used by tracker/*_test.cpp.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace sagitta::testclip {

// Adds a disc of radius r (px) centred at c with peak `amp` over the image: coverage by 8x8
// supersampling (symmetric about c), then the caller blurs the whole frame.
inline void AddDisc(cv::Mat1f& img, cv::Point2d c, double r, double amp) {
  const int x0 = std::max(0, cvFloor(c.x - r - 1)), x1 = std::min(img.cols - 1, cvCeil(c.x + r + 1));
  const int y0 = std::max(0, cvFloor(c.y - r - 1)), y1 = std::min(img.rows - 1, cvCeil(c.y + r + 1));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      int in = 0;
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx) {
          const double px = x - 0.5 + (sx + 0.5) / 8, py = y - 0.5 + (sy + 0.5) / 8;
          in += (px - c.x) * (px - c.x) + (py - c.y) * (py - c.y) <= r * r;
        }
      img(y, x) = static_cast<float>(img(y, x) * (1 - in / 64.0) + amp * in / 64.0);
    }
}

// A textured dark background (deterministic), grey levels ~ 40..90.
inline cv::Mat1f Background(cv::Size size, unsigned seed) {
  cv::Mat1f bg(size);
  std::mt19937 rng(seed);
  cv::Mat1f small(size.height / 16 + 1, size.width / 16 + 1);
  std::uniform_real_distribution<float> u(40, 90);
  for (auto& v : small) v = u(rng);
  cv::resize(small, bg, size, 0, 0, cv::INTER_CUBIC);
  return bg;
}

inline cv::Mat3b ToFrame(const cv::Mat1f& f, double noise_sigma, std::mt19937& rng) {
  cv::Mat1f b;
  cv::GaussianBlur(f, b, cv::Size(0, 0), 0.8);
  if (noise_sigma > 0) {
    std::normal_distribution<float> n(0, static_cast<float>(noise_sigma));
    for (auto& v : b) v += n(rng);
  }
  cv::Mat1b g;
  b.convertTo(g, CV_8U);
  cv::Mat3b out;
  cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
  return out;
}

struct WalkerFrame {
  double t = 0;
  std::array<cv::Point2d, 6> p;  // shoulder .. metatarsal
  bool trochanter_hidden = false;
};

struct WalkerOptions {
  cv::Size size{640, 360};
  double fps = 25;
  double duration_s = 3.0;
  bool right_to_left = false;
  int markers = 6;           // draw only the first N landmarks (fewer = a bad clip)
  bool shoulder = true;      // false: no shoulder marker (one lost on a shirt as bright as itself)
  bool static_distractor = true;
  bool stripe = true;
  double hide_from_s = -1, hide_to_s = -1;  // a dark occluder covers the trochanter
  double radius_px = 4.0;
  unsigned seed = 1;
};

// A crude walker: trunk translating at ~110 px/s, thigh and shank swinging, foot following.
inline WalkerFrame WalkerAt(const WalkerOptions& o, double t) {
  const double dir = o.right_to_left ? -1 : 1;
  const double x = o.size.width * (o.right_to_left ? 0.72 : 0.28) + dir * 110 * t;
  const double w = 2 * CV_PI / 1.1;
  const double hip = 0.35 * std::sin(w * t), knee = 0.35 + 0.3 * std::sin(w * t - 1.2);
  const double thigh = 85, shank = 80;
  WalkerFrame f;
  f.t = t;
  f.p[1] = {x, 110 + 3 * std::sin(2 * w * t)};
  f.p[0] = f.p[1] + cv::Point2d(dir * 8, -70);
  f.p[2] = f.p[1] + cv::Point2d(dir * thigh * std::sin(hip), thigh * std::cos(hip));
  const double sh = hip - knee;
  f.p[3] = f.p[2] + cv::Point2d(dir * shank * std::sin(sh), shank * std::cos(sh));
  const double foot = 0.25 * std::sin(w * t + 0.5);
  auto rot = [&](double dx, double dy) {
    const double c = std::cos(foot), sn = std::sin(foot);
    return cv::Point2d(dir * (c * dx - sn * dy), sn * dx + c * dy);
  };
  f.p[4] = f.p[3] + rot(-14, 12);
  f.p[5] = f.p[3] + rot(40, 14);
  f.trochanter_hidden = t >= o.hide_from_s && t <= o.hide_to_s;
  return f;
}

// Writes the clip (MJPG in .avi would lose precision; FFmpeg's MPEG-4 at high quality is used)
// and returns the truth per frame.
inline std::vector<WalkerFrame> WriteWalkerClip(const std::filesystem::path& path,
                                                const WalkerOptions& o) {
  cv::VideoWriter vw(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                     o.fps, o.size);
  vw.set(cv::VIDEOWRITER_PROP_QUALITY, 100);
  std::vector<WalkerFrame> truth;
  std::mt19937 rng(o.seed);
  const cv::Mat1f bg = Background(o.size, o.seed);
  const int n = static_cast<int>(std::lround(o.duration_s * o.fps));
  for (int i = 0; i < n; ++i) {
    const WalkerFrame f = WalkerAt(o, i / o.fps);
    cv::Mat1f img = bg.clone();
    if (o.stripe) cv::rectangle(img, cv::Rect(0, o.size.height - 30, o.size.width, 6), 230, cv::FILLED);
    if (o.static_distractor) AddDisc(img, {o.size.width * 0.5 + 0.3, 60.6}, o.radius_px, 235);
    for (int l = o.shoulder ? 0 : 1; l < o.markers; ++l) AddDisc(img, f.p[l], o.radius_px, 235);
    if (f.trochanter_hidden)  // an "arm" in front of the trochanter
      cv::rectangle(img, cv::Rect(cvRound(f.p[1].x - 12), cvRound(f.p[1].y - 30), 24, 70), 70, cv::FILLED);
    vw.write(ToFrame(img, 1.5, rng));
    truth.push_back(f);
  }
  return truth;
}

}  // namespace sagitta::testclip
