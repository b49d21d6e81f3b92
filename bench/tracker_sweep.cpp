// The randomised filming-conditions sweep (issue 10 item 7; docs/tracker_sweep.md): renders
// seeded `sagitta synth --random-scene` scenes, tracks each with `sagitta track` at its DEFAULT
// options, scores it against the truth (tracker/track_score.h), measures the speed against a
// decode-only pass, and writes one table row per scene.
//
//   build/bench/tracker_sweep_run --first 1 --count 60 --work DIR --report docs/tracker_sweep.md
//                 [--max-lead-in S] [--max-duration S] [--max-walk S] [--max-height PX] [--keep]
//                 [--seeds A,B,...] [--reuse (keep and re-use rendered scenes)] [--track-args "OPTS"]
//
// A harness, not a Google Benchmark: it runs the product's executables like a user would.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/landmarks.h"
#include "tracker/track_score.h"

namespace fs = std::filesystem;
using sagitta::TrackScore;

namespace {

// A marker less than this brighter than its surroundings in the video (MarkerContrastInVideo,
// grey levels) does not stand out: its marker-frames are not counted as visible. Without the
// shoulder the tracker labels the other five; without any other landmark the scene cannot be
// tracked (exit 4, or a `failed` / `review` verdict, is the right outcome).
constexpr double kMinMarkerContrast = 10.0;

double Run(const std::string& cmd, int& code) {
  const auto t0 = std::chrono::steady_clock::now();
  code = std::system(cmd.c_str());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string LastLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.size() > 90) last = last.substr(0, 90).append("...");
  for (char& c : last)
    if (c == '|') c = '/';
  return last;
}

}  // namespace

int main(int argc, char** argv) {
  int first = 1, count = 60, max_height = 2160;
  double max_lead_in = 30.0, max_duration = 60.0, max_walk = 60.0;
  fs::path work = "tracker_sweep_work", report = "tracker_sweep.md";
  bool keep = false, reuse = false;
  std::string track_args;        // extra `sagitta track` options (e.g. to compare a non-default)
  std::vector<int> seeds;        // --seeds 3,8,20: these instead of --first/--count
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "tracker_sweep: option " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--first") first = std::stoi(next());
    else if (a == "--count") count = std::stoi(next());
    else if (a == "--work") work = next();
    else if (a == "--report") report = next();
    else if (a == "--max-lead-in") max_lead_in = std::stod(next());
    else if (a == "--max-duration") max_duration = std::stod(next());
    else if (a == "--max-walk") max_walk = std::stod(next());
    else if (a == "--max-height") max_height = std::stoi(next());
    else if (a == "--keep") keep = true;
    else if (a == "--reuse") reuse = keep = true;
    else if (a == "--track-args") track_args = next();
    else if (a == "--seeds") {
      std::stringstream list(next());
      for (std::string item; std::getline(list, item, ',');) seeds.push_back(std::stoi(item));
    }
    else {
      std::cerr << "tracker_sweep: unknown option " << a << "\n";
      return 2;
    }
  }
  // SAGITTA_EXE in the environment: a frozen copy of the executable (a rebuild during a long sweep
  // would otherwise replace it under the running scenes).
  const std::string exe = std::getenv("SAGITTA_EXE") ? std::getenv("SAGITTA_EXE") : SAGITTA_EXE;
  fs::create_directories(work);
  std::ostringstream rows;
  int pass = 0, scored = 0, cannot = 0;
  double render_total = 0, track_total = 0;
  std::vector<double> fractions;
  // Rewritten after every scene, so an interrupted sweep leaves the rows done so far.
  const bool listed = !seeds.empty();  // --seeds given (else first..first+count-1)
  // The first `done` seeds: written as a range, or as the list given.
  auto write_report = [&](std::size_t done) {
    std::string which = "Scenes none";
    if (done > 0 && !listed) which = "Scenes " + std::to_string(seeds.front()) + ".." + std::to_string(seeds[done - 1]);
    if (done > 0 && listed) {
      which = "Seeds ";
      for (std::size_t k = 0; k < done; ++k) which += (k ? "," : "") + std::to_string(seeds[k]);
    }
    std::vector<double> sorted = fractions;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    std::ofstream out(report);
    out << "| seed | conditions | RMS px (unblurred / streaks) | max px | % tracked | swaps | wrong-but-tracked | "
           "acq. delay s | speed (decode-only time / track time; x realtime) | verdict |\n"
        << "|---|---|---|---|---|---|---|---|---|---|\n"
        << rows.str() << "\n"
        << which << " (caps: lead-in <= " << max_lead_in << " s, duration <= " << max_duration
        << " s, walk after the lead-in <= " << max_walk
        << " s, height <= " << max_height << " px): " << pass << " of " << scored
        << " scored scenes meet every bar; " << cannot
        << " cannot be tracked (a marker other than the shoulder less than " << kMinMarkerContrast
        << " grey levels brighter than its surroundings, `unseen`); median % tracked " << Fmt("%.1f", 100.0 * median) << "; render "
        << Fmt("%.0f", render_total) << " s, track " << Fmt("%.0f", track_total) << " s in total (wall).\n";
  };
  if (!listed) {
    for (int seed = first; seed < first + count; ++seed) seeds.push_back(seed);
  }
  for (std::size_t si = 0; si < seeds.size(); ++si) {
    const int seed = seeds[si];
    if (si > 0) write_report(si);
    const fs::path dir = work / ("scene_" + std::to_string(seed));
    const bool rendered = reuse && fs::exists(dir / "scene.json") && fs::exists(dir / "clip.mp4");
    if (!rendered) fs::remove_all(dir);
    int code = 0;
    const double render_s = rendered ? 0.0 :
        Run(exe + " synth --random-scene " + std::to_string(seed) + " --max-lead-in " + std::to_string(max_lead_in) +
                " --max-duration " + std::to_string(max_duration) + " --max-walk " + std::to_string(max_walk) +
                " --max-height " + std::to_string(max_height) +
                " --out " + dir.string() + " > " + (work / "synth.log").string() + " 2>&1",
            code);
    render_total += render_s;
    if (code != 0) {
      rows << "| " << seed << " | render failed: " << LastLine(work / "synth.log") << " |\n";
      continue;
    }
    const nlohmann::json sc = nlohmann::json::parse(std::ifstream(dir / "scene.json"));
    const double decode_s = Run("ffmpeg -v error -threads 1 -i " + (dir / "clip.mp4").string() + " -f null - > /dev/null 2>&1", code);
    const double track_s =
        Run(exe + " track " + (dir / "clip.mp4").string() + " " + track_args + " --force --out " +
                (dir / "track").string() + " > " +
                (dir / "track.log").string() + " 2>&1",
            code);
    track_total += track_s;
    const auto& im = sc["image"];
    const auto& mk = sc["markers"];
    const auto& su = sc["subject"];
    const auto& dv = sc["derived"];
    std::ostringstream cond;
    cond << im["width"].get<int>() << "x" << im["height"].get<int>() << "@" << im["fps"].get<int>() << " "
         << mk["look"].get<std::string>() << (mk["look"] == "color" ? std::string("/").append(mk["colour_name"].get<std::string>()) : std::string())
         << " " << Fmt("%.0f", mk["diameter_mm"].get<double>()) << "mm(" << Fmt("%.1f", dv["marker_diameter_px"].get<double>())
         << "px) exp " << Fmt("%.1f", 1e3 * im["exposure_s"].get<double>()) << "ms streak<="
         << Fmt("%.0f", dv["max_streak_px"].get<double>()) << "px noise " << Fmt("%.1f", im["noise"].get<double>())
         << " gain " << Fmt("%.2f", im["gain"].get<double>()) << " crf " << im["crf"].get<int>() << "; "
         << Fmt("%.2f", su["height_m"].get<double>()) << "m " << Fmt("%.1f", su["speed_mps"].get<double>()) << "m/s "
         << su["direction"].get<std::string>() << " " << su["shirt"].get<std::string>() << "/"
         << su["pants"].get<std::string>() << "; lead-in " << Fmt("%.1f", sc["timing"]["lead_in_s"].get<double>())
         << "s; " << (sc["passer"].is_null() ? "" : "passer; ") << sc["distractors"]["static"].size() << " distr.";
    // Markers that do not stand out in the video (measured there, whatever the tracker does).
    sagitta::CsvReadOptions read;
    read.require_frame = true;
    sagitta::TimeSeries truth = sagitta::ReadTimeSeriesCsv(dir / "truth_px.csv", read);
    const auto contrast = sagitta::MarkerContrastInVideo(dir / "clip.mp4", truth, mk["look"] == "color",
                                                         dv["marker_diameter_px"].get<double>() / 2);
    std::array<bool, sagitta::kNumLandmarks> unseen{};
    bool untrackable = false;
    std::string unseen_text;
    for (sagitta::Landmark l : sagitta::kAllLandmarks) {
      const int i = sagitta::LandmarkIndex(l);
      if (!(contrast[i] < kMinMarkerContrast)) continue;
      unseen[i] = true;
      untrackable |= l != sagitta::Landmark::kShoulder;
      unseen_text += (unseen_text.empty() ? "" : ", ") + std::string(sagitta::LandmarkName(l)) + " " +
                     Fmt("%.0f", contrast[i]);
      auto& vis = truth.MutableColumn(std::string(sagitta::LandmarkName(l)) + "_visible");
      std::fill(vis.begin(), vis.end(), 0.0);
    }
    if (!unseen_text.empty()) cond << "; unseen: " << unseen_text;
    cannot += untrackable;
    const std::string cannot_text = untrackable ? "cannot be tracked (unseen markers); " : "";
    const double clip_s = dv["duration_s"].get<double>();
    const std::string speed =
        Fmt("%.2f", decode_s / std::max(1e-9, track_s)).append(" (").append(Fmt("%.1f", clip_s / track_s)).append("x rt)");
    if (code != 0) {
      rows << "| " << seed << " | " << cond.str() << " | — | — | — | — | — | — | " << speed << " | " << cannot_text
           << "exit " << code / 256 << ": " << LastLine(dir / "track.log") << " |\n";
      fractions.push_back(0.0);
      ++scored;
      if (!keep) fs::remove_all(dir);
      continue;
    }
    TrackScore s;
    try {
      s = sagitta::ScoreTrack(sagitta::ReadTimeSeriesCsv(dir / "track" / "landmarks_px.csv", read), truth);
      // An unseen landmark left out (the tracker's five without the shoulder) is not missing.
      std::erase_if(s.missing_landmarks, [&](const std::string& n) {
        return unseen[sagitta::LandmarkIndex(*sagitta::ParseLandmark(n))];
      });
    } catch (const std::exception& e) {
      rows << "| " << seed << " | " << cond.str() << " | scoring failed: " << e.what() << " |\n";
      continue;
    }
    ++scored;
    fractions.push_back(s.tracked_fraction);
    const auto failed = sagitta::FailedBars(s);
    std::string verdict = failed.empty() && !untrackable ? "pass" : cannot_text;
    for (std::size_t k = 0; k < failed.size(); ++k) {
      if (k > 0) verdict += "; ";
      verdict += failed[k];
    }
    if (failed.empty() && !untrackable) ++pass;
    std::string tj_verdict;
    try {
      const nlohmann::json tj = nlohmann::json::parse(std::ifstream(dir / "track" / "track.json"));
      if (tj.contains("verdict")) tj_verdict = std::string(" (track.json: ").append(tj["verdict"].dump()).append(")");
      // A scene that cannot be tracked must not be judged ok.
      if (untrackable && tj.value("verdict", "") == "ok") verdict += "; verdict ok although markers are unseen";
    } catch (...) {
    }
    rows << "| " << seed << " | " << cond.str() << " | " << Fmt("%.2f", s.rms_unblurred_px) << " / "
         << Fmt("%.2f", s.rms_streak_px) << " | " << Fmt("%.1f", s.max_px) << " | "
         << Fmt("%.1f", 100.0 * s.tracked_fraction) << " | " << s.swap_events << " | " << s.wrong_tracked << " | "
         << (std::isfinite(s.acquisition_delay_s) ? Fmt("%.2f", s.acquisition_delay_s) : "never") << " | " << speed
         << " | " << verdict << tj_verdict << " |\n";
    std::cerr << "scene " << seed << ": render " << render_s << " s, track " << track_s << " s, " << verdict << "\n";
    if (!keep) fs::remove_all(dir);
  }
  write_report(seeds.size());
  std::cerr << "tracker_sweep: " << pass << "/" << scored << " pass; report " << report << "\n";
  return 0;
}
