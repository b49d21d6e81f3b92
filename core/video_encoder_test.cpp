#include "core/video_encoder.h"

#include <filesystem>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

// A moving gradient with a bright disc: frame f of a w x h clip.
cv::Mat Frame(int f, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>((x + 3 * f) % 256), static_cast<uchar>(y % 256), 90);
  cv::circle(img, {20 + 7 * f, h / 2}, 9, cv::Scalar(255, 255, 255), cv::FILLED);
  return img;
}

fs::path Encode(const std::string& name, int w, int h, double fps, int frames) {
  const fs::path p = fs::temp_directory_path() / ("sagitta_video_encoder_" + name + ".mp4");
  VideoEncoderOptions o;
  o.width = w;
  o.height = h;
  o.fps = fps;
  VideoEncoder enc(p, o);
  for (int f = 0; f < frames; ++f) {
    const cv::Mat img = Frame(f, w, h);
    enc.Write(img.ptr(), img.step);
  }
  enc.Finish();
  return p;
}

// Every frame comes back, at the rate asked for, close to what was written (H.264 at CRF 20:
// mean absolute error of a few grey levels), and the same frames give the same bytes.
TEST(VideoEncoder, FramesRoundTripAtTheRateAndDeterministically) {
  const int w = 320, h = 240, n = 12;
  const double fps = 30000.0 / 1001.0;
  const fs::path a = Encode("a", w, h, fps, n);
  const fs::path b = Encode("b", w, h, fps, n);
  EXPECT_EQ(ReadTextFile(a), ReadTextFile(b));
  cv::VideoCapture cap(a.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), fps, 1e-3);
  cv::Mat img;
  int f = 0;
  while (cap.read(img)) {
    ASSERT_EQ(img.size(), cv::Size(w, h));
    cv::Mat diff;
    cv::absdiff(img, Frame(f, w, h), diff);
    const cv::Scalar mean = cv::mean(diff);
    EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 4.0) << "frame " << f;
    ++f;
  }
  EXPECT_EQ(f, n);
}

// yuv420p needs even sizes: an odd frame gets one padded row and column, the picture unchanged.
TEST(VideoEncoder, OddFrameSizeIsPaddedNotRejected) {
  const int w = 321, h = 241, n = 5;
  const fs::path p = Encode("odd", w, h, 25, n);
  cv::VideoCapture cap(p.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  cv::Mat img;
  int f = 0;
  while (cap.read(img)) {
    ASSERT_EQ(img.size(), cv::Size(w + 1, h + 1));
    cv::Mat diff;
    cv::absdiff(img(cv::Rect(0, 0, w, h)), Frame(f, w, h), diff);
    const cv::Scalar mean = cv::mean(diff);
    EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 4.0) << "frame " << f;
    ++f;
  }
  EXPECT_EQ(f, n);
}

// A file ffmpeg cannot write gives a ProcessingError naming the file and ffmpeg's complaint,
// not a crash.
TEST(VideoEncoder, UnwritablePathIsAnError) {
  VideoEncoderOptions o;
  o.width = 64;
  o.height = 48;
  try {
    VideoEncoder enc("/nonexistent_dir/x.mp4", o);
    const cv::Mat img(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
    for (int f = 0; f < 3; ++f) enc.Write(img.ptr(), img.step);
    enc.Finish();
    ADD_FAILURE() << "no error";
  } catch (const ProcessingError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.mp4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sagitta
