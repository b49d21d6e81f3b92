// Outputs of `sagitta run` from calibration images on the sample clip (fixture run_default,
// cli/run_fixture.sh): (1) the stage commands run one by one with the same options write
// byte-identical files (calibration, landmarks, kinematics, joint loads); (2) run.json holds the
// resolved options and each input's SHA-256; (3) report.html in headless Chromium: no console
// error or failed request, every chart drawn, every link a file inside the run directory, a
// screenshot that is not blank; (4) the OpenSim exports pass the strict reader and equal the CSVs.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/test_util.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"
#include "core/landmark_table.h"
#include "pipeline/opensim_reader_testing.h"
#include "pipeline/sha256.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;
using ::sagitta::testing::RunSagitta;

const fs::path& kRun = ::sagitta::testing::kRunDefault;
const fs::path& kSynth = ::sagitta::testing::kSynthDefault;
std::string Bytes(const fs::path& p) { return ::sagitta::testing::FileBytes(p); }

TEST(RunOutput, StageCommandsOneByOneGiveIdenticalFiles) {
  ASSERT_TRUE(fs::exists(kRun / "run.json"));
  const nlohmann::json run = ReadJsonFile(kRun / "run.json");
  const nlohmann::json& c = run["options"]["calibrate"];
  const fs::path s = fs::path(SAGITTA_BINARY_DIR) / "run_output_stages";
  fs::remove_all(s);
  fs::create_directories(s);
  char origin_buf[80];
  std::snprintf(origin_buf, sizeof origin_buf, "%.17g,%.17g", c["origin_m"][0].get<double>(), c["origin_m"][1].get<double>());
  char square_buf[40];
  std::snprintf(square_buf, sizeof square_buf, "%.17g", c["plane_square_m"].get<double>());
  auto r = RunSagitta(Cat("calibrate --intrinsics ", kSynth / "calib" / "views", " --board 9x6 --square 0.04 --plane ",
                          kSynth / "calib" / "plane.png", " --plane-board ", c["plane_board"].get<std::string>(),
                          " --plane-square ", square_buf, " --origin ", origin_buf, " --out ", s / "calib.yml"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSagitta(Cat("track ", kSynth / "clip.mp4", " --calib ", s / "calib.yml", " --out ", s / "track"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSagitta(Cat("kinematics ", s / "track" / "landmarks_px.csv", " --calib ", s / "calib.yml", " --subject ",
                     kSynth / "subject.yml", " --forces ", kSynth / "forces.csv", " --out ", s / "kinematics"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSagitta(Cat("dynamics --kinematics ", s / "kinematics", " --forces ", kSynth / "forces.csv", " --subject ",
                     kSynth / "subject.yml", " --out ", s / "dynamics"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(Bytes(s / "calib.yml"), Bytes(kRun / "calibration" / "calib.yml"));
  for (const char* f : {"track/landmarks_px.csv", "kinematics/landmarks_m.csv", "kinematics/angles.csv",
                        "kinematics/segments.csv", "dynamics/joint_loads.csv", "dynamics/joint_loads_cycles.csv"}) {
    const std::string a = Bytes(s / f), b = Bytes(kRun / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between `sagitta run` and the stage commands";
  }
}

TEST(RunOutput, RunJsonHasOptionsAndInputHashes) {
  const nlohmann::json run = ReadJsonFile(kRun / "run.json");
  const nlohmann::json& in = run["inputs"];
  EXPECT_EQ(in["video"]["sha256"], Sha256File(kSynth / "clip.mp4"));
  EXPECT_EQ(in["subject"]["sha256"], Sha256File(kSynth / "subject.yml"));
  EXPECT_EQ(in["forces"]["sha256"], Sha256File(kSynth / "forces.csv"));
  EXPECT_EQ(in["plane_image"]["sha256"], Sha256File(kSynth / "calib" / "plane.png"));
  ASSERT_EQ(in["calibration_images"].size(), 15u);
  EXPECT_EQ(in["calibration_images"][0]["sha256"], Sha256File(kSynth / "calib" / "views" / "view_01.png"));
  const nlohmann::json& o = run["options"];
  EXPECT_EQ(o["track"]["rate"], 25.0);
  EXPECT_EQ(o["kinematics"]["fit"], true);
  EXPECT_EQ(o["dynamics"]["convention"], "winter");
  EXPECT_EQ(o["calibrate"]["board"], "9x6");
}

// Runs a shell command; stdout and stderr into the strings.
int Shell(const std::string& cmd, std::string* out, std::string* err, const fs::path& tmp) {
  const int status = std::system((cmd + " >" + (tmp / "out.txt").string() + " 2>" + (tmp / "err.txt").string()).c_str());
  *out = Bytes(tmp / "out.txt");
  *err = Bytes(tmp / "err.txt");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Chromium(const fs::path& profile) {
  return Cat("timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
             "--disable-background-networking --disable-component-update --disable-sync "
             "--enable-logging=stderr --v=0 --user-data-dir=", profile.string());
}

std::string UrlDecode(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      o += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      o += s[i];
    }
  }
  return o;
}

TEST(RunOutput, ReportRendersInHeadlessChromium) {
  const fs::path report = kRun / "report.html";
  ASSERT_TRUE(fs::exists(report));
  const std::string html = Bytes(report);
  for (const char* remote : {"src=\"http", "href=\"http", "src=\"//", "href=\"//", "url(http"}) {
    EXPECT_EQ(html.find(remote), std::string::npos) << "a network reference in the page: " << remote;
  }
  const fs::path tmp = fs::path(SAGITTA_BINARY_DIR) / "run_output_browser";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "profile");
  // The page plus a probe: errors and console.error recorded from the first script on; after the
  // load event, a JSON of every canvas' drawn-pixel count, every image's load state and every
  // link's resolved URL written into the DOM, which --dump-dom prints.
  const std::string probe_head =
      "<script>window.__errs=[];addEventListener('error',e=>__errs.push('error: '+(e.message||"
      "(e.target&&(e.target.src||e.target.href))||'?')),true);const __ce=console.error;"
      "console.error=function(){__errs.push('console.error: '+Array.from(arguments).join(' '));__ce.apply(console,arguments)};"
      "</script>";
  const std::string probe_tail =
      "<script>addEventListener('load',()=>{const r={errors:__errs,canvases:[],images:[],links:[]};"
      "for(const c of document.querySelectorAll('canvas')){const d=c.getContext('2d').getImageData(0,0,c.width,c.height).data;"
      "let n=0;for(let i=3;i<d.length;i+=4)if(d[i]>0)n++;r.canvases.push({id:c.id,drawn:n,total:c.width*c.height});}"
      "for(const i of document.images)r.images.push({src:i.src,ok:i.complete&&i.naturalWidth>0});"
      "for(const a of document.querySelectorAll('a[href]'))r.links.push(a.href);"
      "const p=document.createElement('pre');p.id='probe';p.textContent=JSON.stringify(r);document.body.appendChild(p);});</script>";
  std::string probed = html;
  probed.insert(probed.find("<head>") + 6, probe_head);
  probed.insert(probed.rfind("</body>"), probe_tail);
  const fs::path page = kRun / ".browser_probe.html";  // beside report.html: same relative links
  AtomicWriteFile(page, probed);
  std::string out, err;
  const int code = Shell(Chromium(tmp / "profile") + " --virtual-time-budget=15000 --dump-dom file://" + page.string(),
                         &out, &err, tmp);
  fs::remove(page);
  ASSERT_EQ(code, 0) << err;
  const std::string key = "<pre id=\"probe\">";
  const auto a = out.find(key);
  ASSERT_NE(a, std::string::npos) << "probe did not run; stderr:\n" << err;
  std::string js = out.substr(a + key.size(), out.find("</pre>", a) - a - key.size());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (std::size_t p = 0; (p = js.find(from, p)) != std::string::npos; p += to.size()) js.replace(p, from.size(), to);
  }
  const nlohmann::json r = nlohmann::json::parse(js);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump();
  // Chromium's own log of the page: console errors and failed loads.
  EXPECT_EQ(err.find("Failed to load resource"), std::string::npos) << err;
  EXPECT_EQ(err.find("Uncaught"), std::string::npos) << err;
  EXPECT_EQ(err.find(":ERROR:CONSOLE"), std::string::npos) << err;
  // Every chart drawn: at least 2 % of the canvas painted (axes, labels and curves).
  ASSERT_GE(r["canvases"].size(), 20u);
  for (const auto& c : r["canvases"]) {
    EXPECT_GT(c["drawn"].get<double>(), 0.02 * c["total"].get<double>()) << c["id"];
  }
  ASSERT_GE(r["images"].size(), 5u);  // calibration check images at least
  for (const auto& i : r["images"]) EXPECT_TRUE(i["ok"].get<bool>()) << i["src"];
  // Every link: a file inside the run directory.
  const std::string base = "file://" + fs::weakly_canonical(kRun).string() + "/";
  ASSERT_GE(r["links"].size(), 5u);
  for (const auto& l : r["links"]) {
    const std::string url = l.get<std::string>();
    ASSERT_EQ(url.rfind(base, 0), 0u) << url << " is not inside " << base;
    const fs::path target = UrlDecode(url.substr(7));
    EXPECT_TRUE(fs::is_regular_file(target)) << url;
  }
  // A screenshot of the page as shown: not blank.
  const fs::path shot = tmp / "report.png";
  ASSERT_EQ(Shell(Chromium(tmp / "profile") + " --virtual-time-budget=15000 --window-size=1280,4000 --screenshot=" +
                      shot.string() + " file://" + report.string(),
                  &out, &err, tmp),
            0)
      << err;
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty()) << err;
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  const double non_white = static_cast<double>(cv::countNonZero(img < 240)) / img.total();
  std::printf("browser: %zu charts, %zu images, %zu links; screenshot %dx%d, %.1f %% non-white, grey SD %.1f\n",
              r["canvases"].size(), r["images"].size(), r["links"].size(), img.cols, img.rows, 100 * non_white, sd[0]);
  EXPECT_GT(non_white, 0.03);
  EXPECT_GT(sd[0], 15.0);
}

TEST(RunOutput, OpenSimExportsPassTheStrictReaderAndEqualTheCsvs) {
  const auto trc = testing::ReadTrcStrict((kRun / "export" / "markers.trc").string());
  const LandmarkTable lm = ReadLandmarkCsv(kRun / "kinematics" / "landmarks_m.csv");
  ASSERT_EQ(trc.time.size(), lm.rows());
  ASSERT_EQ(trc.labels.size(), 6u);
  std::size_t missing = 0;
  for (std::size_t r = 0; r < lm.rows(); ++r) {
    EXPECT_NEAR(trc.time[r], lm.time_s[r], 1e-9);
    for (std::size_t m = 0; m < 6; ++m) {
      const Landmark l = *ParseLandmark(trc.labels[m]);
      const double x = lm.x[LandmarkIndex(l)][r], y = lm.y[LandmarkIndex(l)][r];
      if (!std::isfinite(x)) {
        EXPECT_TRUE(std::isnan(trc.values[r][3 * m]));
        ++missing;
        continue;
      }
      EXPECT_NEAR(trc.values[r][3 * m], x, 1e-8);
      EXPECT_NEAR(trc.values[r][3 * m + 1], y, 1e-8);
      EXPECT_EQ(trc.values[r][3 * m + 2], 0.0);
    }
  }
  const auto ang = testing::ReadMotStrict((kRun / "export" / "angles.mot").string());
  EXPECT_EQ(ang.header.at("inDegrees"), "yes");
  const TimeSeries csv = ReadTimeSeriesCsv(kRun / "kinematics" / "angles.csv");
  std::size_t row = 0, compared = 0;
  for (std::size_t r = 0; r < ang.time.size(); ++r) {
    while (row < csv.rows() && csv.time_s()[row] < ang.time[r] - 1e-9) ++row;
    ASSERT_LT(row, csv.rows());
    for (std::size_t c = 1; c < ang.labels.size(); ++c) {
      EXPECT_NEAR(ang.values[r][c - 1], csv.Column(ang.labels[c] + "_deg")[row], 1e-5) << ang.labels[c];
      ++compared;
    }
  }
  EXPECT_GT(ang.time.size(), csv.rows() / 2);
  const auto grf = testing::ReadMotStrict((kRun / "export" / "grf.mot").string());
  const TimeSeries f = ReadTimeSeriesCsv(kSynth / "forces.csv");
  ASSERT_EQ(grf.time.size(), f.rows());
  double peak = 0;
  for (std::size_t r = 0; r < f.rows(); ++r) {
    EXPECT_NEAR(grf.time[r], f.time_s()[r], 1e-9);
    const double fy = f.Column("fy_N")[r];
    if (std::fabs(fy) >= 20) {  // the contact threshold: below it the export writes zero load
      EXPECT_NEAR(grf.values[r][0], f.Column("fx_N")[r], 1e-6);  // left to right: X = lab x
      EXPECT_NEAR(grf.values[r][1], fy, 1e-6);
      EXPECT_NEAR(grf.values[r][3], f.Column("cop_x_m")[r], 1e-9);
      peak = std::max(peak, fy);
    }
  }
  EXPECT_GT(peak, 400.0);  // the stance is in the file
  std::printf("exports: markers.trc %zu frames (%zu missing marker-frames), angles.mot %zu rows (%zu values), grf.mot %zu rows\n",
              trc.time.size(), missing, ang.time.size(), compared, grf.time.size());
}

TEST(RunOutput, BadSubjectFailsBeforeTracking) {
  const fs::path d = fs::path(SAGITTA_BINARY_DIR) / "run_output_badsubject";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "subject.yml") << "mass_kg: -3\n";
  const auto r = RunSagitta(Cat("run ", kSynth / "clip.mp4", " --calib ", kRun / "calibration" / "calib.yml",
                                " --subject ", d / "subject.yml", " --out ", d / "out"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("subject.yml"));
  EXPECT_FALSE(fs::exists(d / "out" / "track")) << "the tracker must not have run";
}

// A camera turning to follow the walker (synth --pan-px-per-s: the image moves 150 px/s, 300 px
// over the 2 s clip): `track` follows the markers in image coordinates and says the camera moved
// (track.json, a warning); `kinematics` with a calibration and `run` refuse to map its pixels to
// metres (exit 3, naming the clip or track.json), writing nothing.
TEST(RunOutput, PanningCameraIsTrackedButNotMappedToMetres) {
  const fs::path d = fs::path(SAGITTA_BINARY_DIR) / "run_output_pan";
  fs::remove_all(d);
  auto r = RunSagitta(Cat("synth --pan-px-per-s 150 --duration 2 --no-calib --out ", d / "data"));
  ASSERT_EQ(r.code, 0) << r.output;
  r = RunSagitta(Cat("track ", d / "data" / "clip.mp4", " --out ", d / "track"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("the camera moved during the clip"));
  const nlohmann::json tj = ReadJsonFile(d / "track" / "track.json");
  EXPECT_TRUE(tj["camera"]["moved"].get<bool>());
  // The background moves left by 150 px/s between the first and the last measured frame.
  const double span = tj["camera"]["last_measured_time_s"].get<double>() - tj["camera"]["first_measured_time_s"].get<double>();
  EXPECT_GT(span, 1.5);
  EXPECT_NEAR(tj["camera"]["final_shift_px"][0].get<double>(), -150.0 * span, 3.0);
  r = RunSagitta(Cat("kinematics ", d / "track" / "landmarks_px.csv", " --calib ", kRun / "calibration" / "calib.yml",
                     " --subject ", d / "data" / "subject.yml", " --out ", d / "kin"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("camera.moved = true"));
  EXPECT_FALSE(fs::exists(d / "kin"));
  r = RunSagitta(Cat("run ", d / "data" / "clip.mp4", " --calib ", kRun / "calibration" / "calib.yml", " --subject ",
                     d / "data" / "subject.yml", " --out ", d / "run"));
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("the camera moved during the clip"));
  EXPECT_FALSE(fs::exists(d / "run" / "run.json"));
}

}  // namespace
}  // namespace sagitta
