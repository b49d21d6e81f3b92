// Why a sweep scene is not labelled (docs/tracker_sweep.md): for frames of a synth clip where
// all landmarks are visible, the whole-frame blobs of each look (white, chroma) at the
// acquisition's level, each landmark's nearest blob (distance, contrast rank), and which body
// rule rejects the true six (each rule relaxed in turn).
//   label_diagnose SCENE_DIR [STEP]
#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "core/csv.h"
#include "core/landmarks.h"
#include "tracker/acquisition.h"
#include "tracker/blob_detector.h"

using namespace sagitta;

int main(int argc, char** argv) {
  if (argc < 2) { std::cerr << "label_diagnose SCENE_DIR [STEP]\n"; return 2; }
  const std::string dir = argv[1];
  const int step = argc > 2 ? std::stoi(argv[2]) : 10;
  CsvReadOptions read;
  read.require_frame = true;
  const TimeSeries truth = ReadTimeSeriesCsv(dir + "/truth_px.csv", read);
  std::map<long long, std::size_t> truth_row;
  for (std::size_t r = 0; r < truth.rows(); ++r) truth_row[truth.frame()[r]] = r;
  auto at = [&](std::string_view landmark, const char* field, std::size_t r) {
    return truth.Column(std::string(landmark) + field)[r];
  };
  cv::VideoCapture cap(dir + "/clip.mp4", cv::CAP_FFMPEG);
  cv::Mat bgr;
  std::vector<std::pair<const char*, BlobDetector>> dets;
  {
    BlobDetectorOptions w; w.marker = MarkerKind::kWhite;
    BlobDetectorOptions c; c.marker = MarkerKind::kColor; c.color_cue = ColorCue::kChroma;
    dets.emplace_back("white", BlobDetector(w));
    dets.emplace_back("chroma", BlobDetector(c));
  }
  std::vector<double> level(dets.size(), 0.0);
  AcquisitionThresholds th;
  for (long long f = 0; cap.read(bgr); ++f) {
    if (f == 0)
      for (size_t d = 0; d < dets.size(); ++d) {
        const double noise = dets[d].second.EstimateNoise(bgr);
        level[d] = std::max(20.0, 8.0 * noise);
        std::cout << dets[d].first << ": noise " << noise << " level " << level[d] << "\n";
      }
    const auto row = truth_row.find(f);
    if (f % step != 0 || row == truth_row.end()) continue;
    const std::size_t tr = row->second;
    bool all = true;
    for (const Landmark l : kAllLandmarks) all &= at(LandmarkName(l), "_visible", tr) > 0.5;
    if (!all) continue;
    for (size_t d = 0; d < dets.size(); ++d) {
      std::vector<Blob> blobs;
      dets[d].second.Detect(bgr, cv::Rect(0, 0, bgr.cols, bgr.rows), &blobs, level[d], true);
      double strongest = 0;
      for (const Blob& b : blobs) strongest = std::max(strongest, b.contrast);
      std::cout << "frame " << f << " " << dets[d].first << ": " << blobs.size() << " blobs, strongest " << strongest << "\n";
      std::vector<Blob> six;
      bool found = true;
      for (const Landmark l : kAllLandmarks) {
        const std::string_view n = LandmarkName(l);
        const cv::Point2d p(at(n, "_x_px", tr), at(n, "_y_px", tr));
        int best = -1;
        double bd = 1e9;
        for (int j = 0; j < static_cast<int>(blobs.size()); ++j) {
          const double dd = cv::norm(blobs[j].center - p);
          if (dd < bd) { bd = dd; best = j; }
        }
        int rank = 0;
        if (best >= 0)
          for (const Blob& b : blobs) rank += b.contrast > blobs[best].contrast;
        std::cout << "  " << n << " (" << p.x << "," << p.y << ") nearest " << bd << " px";
        if (best >= 0)
          std::cout << " contrast " << blobs[best].contrast << " (rank " << rank << ", rel " << blobs[best].contrast / strongest
                    << ") area " << blobs[best].area_px << (blobs[best].streak ? " streak" : "");
        std::cout << "\n";
        if (best < 0 || bd > 3) found = false;
        else six.push_back(blobs[best]);
      }
      if (!found) continue;
      for (bool rtl : {false, true}) {
        if (LabelSet(six, kAllLandmarkSet, rtl, th)) { std::cout << "  true six pass (rtl " << rtl << ")\n"; continue; }
        std::vector<std::pair<const char*, AcquisitionThresholds>> relax;
        AcquisitionThresholds r = th; r.min_step_fraction = 0; relax.emplace_back("step", r);
        r = th; r.min_thigh_to_leg = 0; r.max_thigh_to_leg = 1e9; relax.emplace_back("thigh/leg", r);
        r = th; r.min_trunk_to_thigh = 0; r.max_trunk_to_thigh = 1e9; relax.emplace_back("trunk/thigh", r);
        r = th; r.foot_reach = 1e9; relax.emplace_back("foot reach", r);
        r = th; r.max_area_spread = 1e9; relax.emplace_back("area spread", r);
        r = th; r.min_foot_dx = 0; relax.emplace_back("foot dx", r);
        r = th; r.max_trunk_lean_deg = r.max_thigh_lean_deg = r.max_leg_lean_deg = 89.9; relax.emplace_back("lean", r);
        r = th; r.min_foot_to_leg = 0; r.max_foot_to_leg = 1e9; relax.emplace_back("foot/leg", r);
        std::cout << "  true six FAIL (rtl " << rtl << "); passes when relaxed:";
        for (auto& [n, a] : relax) if (LabelSet(six, kAllLandmarkSet, rtl, a)) std::cout << " " << n;
        std::cout << "\n";
      }
    }
  }
}
