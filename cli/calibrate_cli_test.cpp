// `sagitta calibrate` end to end: the real binary on OpenCV's sample views and on bad input
// (exit code, one-line message, nothing left behind).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/test_util.h"

namespace {
namespace fs = std::filesystem;
using ::sagitta::testing::RunSagitta;
using ::testing::HasSubstr;

const fs::path kSample = fs::path(SAGITTA_TESTDATA_DIR) / "opencv_calib_left";

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(SAGITTA_BINARY_DIR) / "test_out" / "calibrate_cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A path, single-quoted for the shell.
struct Q {
  explicit Q(const fs::path& p) : path(p) {}
  fs::path path;
};

void Put(std::ostringstream& os, const Q& q) { os << '\'' << q.path.string() << '\''; }
template <typename T>
void Put(std::ostringstream& os, const T& v) {
  os << v;
}

// Joins the pieces of a command line (GCC 12 warns falsely on `"literal" + std::string` at -O3).
template <typename... Args>
std::string Cmd(const Args&... args) {
  std::ostringstream os;
  (Put(os, args), ...);
  return os.str();
}

// A uniform grey 8-bit PGM: an image with no board in it.
void WriteBlankPgm(const fs::path& p, int w = 640, int h = 480) {
  std::ofstream out(p, std::ios::binary);
  out << "P5\n" << w << " " << h << "\n255\n";
  out << std::string(static_cast<size_t>(w) * h, static_cast<char>(128));
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Non-zero exit with the expected code, exactly one line of output naming the problem, and no
// output files of any kind next to the requested calibration file.
void ExpectCleanFailure(const sagitta::testing::RunResult& r, int code, const std::string& needle, const fs::path& out) {
  EXPECT_EQ(r.code, code) << r.output;
  EXPECT_THAT(r.output, HasSubstr(needle));
  ASSERT_FALSE(r.output.empty());
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one line: " << r.output;
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_FALSE(fs::exists(fs::path(out).replace_extension(".json")));
  EXPECT_FALSE(fs::exists(out.parent_path() / (out.stem().string() + "_check")));
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temp left: " << e.path();
  }
}

TEST(CalibrateCli, OpenCvSampleWithTheSampleSettingsMatchesItsResult) {
  const fs::path d = FreshDir("sample");
  const auto r = RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample),
                            " --board 9x6 --square 0.025 --fix-aspect --subpix-window 11 --keep-outliers --out ",
                            Q(d / "calib.yml")));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = ReadJson(d / "calib.json");
  EXPECT_NEAR(s["rms_px"].get<double>(), 0.3926, 0.02);  // OpenCV's left_intrinsics.yml
  EXPECT_NEAR(s["camera_matrix"][0][0].get<double>(), 535.9157, 0.005 * 535.9157);
  EXPECT_NEAR(s["camera_matrix"][1][1].get<double>(), 535.9157, 0.005 * 535.9157);
  EXPECT_NEAR(s["camera_matrix"][0][2].get<double>(), 342.2832, 0.005 * 342.2832);
  EXPECT_NEAR(s["camera_matrix"][1][2].get<double>(), 235.5708, 0.005 * 235.5708);
  EXPECT_EQ(s["views_total"], 13);
  EXPECT_EQ(s["views_used"], 13);
  EXPECT_EQ(s["views"].size(), 13u);
  EXPECT_GT(s["coverage"].get<double>(), 0.2);
  const std::string yml = ReadText(d / "calib.yml");
  for (const char* key : {"camera_matrix:", "distortion_coefficients:", "image_width: 640", "image_height: 480",
                          "world_frame:", "rms:"}) {
    EXPECT_THAT(yml, HasSubstr(key));
  }
  EXPECT_THAT(yml, ::testing::Not(HasSubstr("homography:")));  // no plane given
  EXPECT_TRUE(fs::exists(d / "calib_check" / "corners_left01.png"));
  EXPECT_TRUE(fs::exists(d / "calib_check" / "corners_left14.png"));
  EXPECT_TRUE(fs::exists(d / "calib_check" / "undistorted.png"));
}

TEST(CalibrateCli, PlaneFromABoardImageWritesHomographyAndGrid) {
  const fs::path d = FreshDir("plane");
  const auto r = RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --board 9x6 --square 0.025 --plane ",
                            Q(kSample / "left12.jpg"), " --origin 0.5,1.2 --out ", Q(d / "cam.yml")));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = ReadJson(d / "cam.json");
  ASSERT_TRUE(s["plane"].is_object());
  EXPECT_EQ(s["plane"]["method"], "board_pose");
  EXPECT_EQ(s["plane"]["reference_points"], 54);
  // The board's own corners must be reproduced to well under a pixel by the fitted mapping.
  EXPECT_LT(s["plane"]["residual_rms_px"].get<double>(), 0.5);
  EXPECT_THAT(ReadText(d / "cam.yml"), HasSubstr("homography:"));
  EXPECT_TRUE(fs::exists(d / "cam_check" / "plane_grid.png"));
  // Same input, same files.
  const fs::path d2 = FreshDir("plane2");
  ASSERT_EQ(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --board 9x6 --square 0.025 --plane ",
                       Q(kSample / "left12.jpg"), " --origin 0.5,1.2 --out ", Q(d2 / "cam.yml")))
                .code,
            0);
  EXPECT_EQ(ReadText(d / "cam.yml"), ReadText(d2 / "cam.yml"));
  EXPECT_EQ(ReadText(d / "cam_check" / "plane_grid.png"), ReadText(d2 / "cam_check" / "plane_grid.png"));
}

TEST(CalibrateCli, NoBoardInAnyView) {
  const fs::path d = FreshDir("noboard");
  fs::create_directories(d / "views");
  for (int i = 0; i < 6; ++i) WriteBlankPgm(d / "views" / Cmd("v", i, ".pgm"));
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "views"), " --square 0.025 --out ", Q(d / "c.yml"))),
                     3, "no 9x6 board found in any of the 6 views", d / "c.yml");
}

TEST(CalibrateCli, SingleView) {
  const fs::path d = FreshDir("single");
  fs::create_directories(d / "views");
  fs::copy_file(kSample / "left01.jpg", d / "views" / "left01.jpg");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "views"), " --square 0.025 --out ", Q(d / "c.yml"))),
                     3, "only 1 view", d / "c.yml");
}

TEST(CalibrateCli, CorruptImage) {
  const fs::path d = FreshDir("corrupt");
  fs::create_directories(d / "views");
  for (const char* f : {"left01.jpg", "left02.jpg", "left03.jpg", "left04.jpg", "left05.jpg", "left06.jpg"}) {
    fs::copy_file(kSample / f, d / "views" / f);
  }
  std::ofstream(d / "views" / "left07.png") << "\x89PNG\r\n this is not really a PNG";
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "views"), " --square 0.025 --out ", Q(d / "c.yml"))),
                     3, "left07.png: cannot decode image", d / "c.yml");
}

TEST(CalibrateCli, WrongBoardSize) {
  const fs::path d = FreshDir("wrongsize");
  // A sub-grid of the real board: the classic detector finds it, the size check must not.
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --board 8x6 --square 0.025 --out ",
                                Q(d / "c.yml"))),
                     3, "not --board 8x6", d / "c.yml");
  // A larger grid than the board: never found.
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --board 10x7 --square 0.025 --out ",
                                Q(d / "c.yml"))),
                     3, "no 10x7 board found", d / "c.yml");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --board 9by6 --square 0.025 --out ",
                                Q(d / "c.yml"))),
                     3, "option --board = 9by6", d / "c.yml");
}

TEST(CalibrateCli, VideoWithNoBoard) {
  const fs::path d = FreshDir("video");
  const std::string make = Cmd("ffmpeg -loglevel error -y -f lavfi -i testsrc=size=320x240:rate=10:duration=3 "
                               "-pix_fmt yuv420p ", Q(d / "noboard.mp4"));
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg CLI not installed";
  ASSERT_EQ(std::system(make.c_str()), 0);
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "noboard.mp4"), " --square 0.025 --out ",
                                Q(d / "c.yml"))),
                     3, "board found in any of the", d / "c.yml");
  // A file that is not a video at all.
  std::ofstream(d / "notes.txt") << "hello\n";
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "notes.txt"), " --square 0.025 --out ",
                                Q(d / "c.yml"))),
                     3, "notes.txt", d / "c.yml");
}

TEST(CalibrateCli, TooFewUsableViewsAndPoorCoverageAreProcessingErrors) {
  const fs::path d = FreshDir("few");
  fs::create_directories(d / "views");
  fs::copy_file(kSample / "left01.jpg", d / "views" / "left01.jpg");
  fs::copy_file(kSample / "left03.jpg", d / "views" / "left03.jpg");
  for (int i = 0; i < 4; ++i) WriteBlankPgm(d / "views" / Cmd("blank", i, ".pgm"));
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(d / "views"), " --square 0.025 --out ", Q(d / "c.yml"))),
                     4, "only 2 usable views", d / "c.yml");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --min-coverage 0.95 --out ",
                                Q(d / "c.yml"))),
                     4, "% of the image", d / "c.yml");
}

TEST(CalibrateCli, PlaneErrors) {
  const fs::path d = FreshDir("planeerr");
  WriteBlankPgm(d / "blank.pgm");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --plane ",
                                Q(d / "blank.pgm"), " --origin 0,1 --out ", Q(d / "c.yml"))),
                     3, "no 9x6 board found in the plane image", d / "c.yml");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --plane ",
                                Q(kSample / "left12.jpg"), " --out ", Q(d / "c.yml"))),
                     3, "--origin is required", d / "c.yml");
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --plane ",
                                Q(kSample / "left12.jpg"), " --origin '0;1' --out ", Q(d / "c.yml"))),
                     3, "option --origin = 0;1", d / "c.yml");
  std::ofstream(d / "pts.yml") << "point_a_px: [100, 200]\ndistance_m: 1.0\n";
  ExpectCleanFailure(RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --plane-points ",
                                Q(d / "pts.yml"), " --out ", Q(d / "c.yml"))),
                     3, "'point_b_px'", d / "c.yml");
}

TEST(CalibrateCli, PlanePointsFallback) {
  const fs::path d = FreshDir("points");
  std::ofstream(d / "pts.yml") << "point_a_px: [100, 200]\npoint_b_px: [500, 210]\ndistance_m: 2.0\n"
                                  "ground_px: [[50, 400], [600, 410]]\npoint_a_x_m: 0.5\n";
  const auto r = RunSagitta(Cmd("calibrate --intrinsics ", Q(kSample), " --square 0.025 --plane-points ",
                            Q(d / "pts.yml"), " --out ", Q(d / "c.yml")));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = ReadJson(d / "c.json");
  EXPECT_EQ(s["plane"]["method"], "two_points");
  EXPECT_THAT(ReadText(d / "c.yml"), HasSubstr("homography:"));
}

}  // namespace
