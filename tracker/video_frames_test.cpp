#include "tracker/video_frames.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

// Frame i of a test clip shows i in binary as 8 black / white columns, so a decoded frame tells
// which source frame it is (immune to the codec's small level shifts).
fs::path WriteGreyClip(const std::string& name, double fps, int frames) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  cv::VideoWriter vw(p.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                     cv::Size(64, 48));
  EXPECT_TRUE(vw.isOpened());
  for (int i = 0; i < frames; ++i) {
    cv::Mat3b img(48, 64, cv::Vec3b::all(0));
    for (int b = 0; b < 8; ++b)
      if (i & (1 << b)) img(cv::Rect(8 * b, 0, 8, 48)).setTo(cv::Scalar::all(255));
    vw.write(img);
  }
  return p;
}

int SourceIndex(const cv::Mat& bgr) {
  int i = 0;
  for (int b = 0; b < 8; ++b)
    if (cv::mean(bgr(cv::Rect(8 * b + 2, 8, 4, 32)))[0] > 128) i |= 1 << b;
  return i;
}

// Re-times a clip with an ffmpeg filter, keeping the given timestamps (no frame-rate forcing).
fs::path Ffmpeg(const fs::path& in, const std::string& name, const std::string& vf) {
  const fs::path out = fs::path(::testing::TempDir()) / name;
  const std::string cmd = "ffmpeg -loglevel error -y -i " + in.string() + " -vf \"" + vf +
                          "\" -fps_mode passthrough -enc_time_base 1/1000 -c:v mpeg4 -q:v 2 " + out.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

struct Sample { long long index; double t; int source; };
std::vector<Sample> ReadAll(FrameSampler& s) {
  std::vector<Sample> out;
  cv::Mat bgr;
  long long i;
  double t;
  const uchar* data = nullptr;
  while (s.Next(bgr, &i, &t)) {
    // Streaming: one frame buffer, reused for every frame.
    if (data) {
      EXPECT_EQ(bgr.data, data);
    }
    data = bgr.data;
    out.push_back({i, t, SourceIndex(bgr)});
  }
  return out;
}

TEST(FrameSampler, TwentyFiveHzFromFiftyFpsByTimestamp) {
  const fs::path clip = WriteGreyClip("f50.mp4", 50, 60);
  FrameSamplingOptions o;  // 25 Hz
  FrameSampler s(clip, o);
  const auto v = ReadAll(s);
  ASSERT_EQ(v.size(), 30u);
  for (size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(v[k].index, static_cast<long long>(2 * k));
    EXPECT_EQ(v[k].source, static_cast<int>(2 * k));
    EXPECT_NEAR(v[k].t, 0.04 * k, 1e-6);
  }
  EXPECT_EQ(s.stats().decoded, 60);
  EXPECT_EQ(s.stats().dropped, 0);
  EXPECT_FALSE(s.stats().variable_frame_rate);
}

TEST(FrameSampler, NativeRateKeepsEveryFrame) {
  const fs::path clip = WriteGreyClip("f50n.mp4", 50, 40);
  FrameSamplingOptions o;
  o.native = true;
  FrameSampler s(clip, o);
  const auto v = ReadAll(s);
  ASSERT_EQ(v.size(), 40u);
  EXPECT_NEAR(s.output_rate_hz(), 50.0, 1e-6);
  for (size_t k = 0; k < v.size(); ++k) EXPECT_EQ(v[k].source, static_cast<int>(k));
}

// Two source frames removed with their timestamps kept: the samples at those times are skipped
// (not replaced by a neighbour, which choosing by index would do) and the drop is reported.
TEST(FrameSampler, DroppedFramesAreReportedNotFilled) {
  const fs::path clip = WriteGreyClip("f25.mp4", 25, 40);
  const fs::path dropped = Ffmpeg(clip, "f25drop.mp4", "select='not(between(n,10,11))'");
  FrameSampler s(dropped, FrameSamplingOptions{});
  const auto v = ReadAll(s);
  ASSERT_EQ(v.size(), 38u);
  for (const Sample& x : v) {
    EXPECT_NE(x.source, 10);
    EXPECT_NE(x.source, 11);
    EXPECT_NEAR(x.t, 0.04 * x.source, 1e-6) << "source " << x.source;
  }
  EXPECT_EQ(s.stats().dropped, 2);
  EXPECT_EQ(s.stats().missed_targets, 2);
  EXPECT_FALSE(s.stats().variable_frame_rate);
}

// Alternating 30 / 50 ms intervals: a variable frame rate; each 25 Hz sample takes the frame
// nearest its time.
TEST(FrameSampler, VariableFrameRateIsDetected) {
  const fs::path clip = WriteGreyClip("f25v.mp4", 25, 40);
  const fs::path vfr = Ffmpeg(clip, "f25vfr.mp4", "setpts='(N*0.04+0.01*mod(N,2))/TB'");
  FrameSampler s(vfr, FrameSamplingOptions{});
  const auto v = ReadAll(s);
  EXPECT_TRUE(s.stats().variable_frame_rate);
  for (const Sample& x : v) {
    const double tk = std::round(x.t / 0.04) * 0.04;
    EXPECT_LE(std::abs(x.t - tk), 0.0201) << x.source;
  }
}

TEST(FrameSampler, BadInputsAreInputErrors) {
  EXPECT_THROW(FrameSampler("/nonexistent/clip.mp4", {}), InputError);
  const fs::path junk = fs::path(::testing::TempDir()) / "junk.mp4";
  std::ofstream(junk) << "this is not a video\n";
  EXPECT_THROW(FrameSampler(junk, {}), InputError);
  const fs::path clip = WriteGreyClip("f25r.mp4", 25, 10);
  FrameSamplingOptions o;
  o.rate_hz = 50;
  EXPECT_THROW(FrameSampler(clip, o), InputError);
  o.rate_hz = -1;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace sagitta
