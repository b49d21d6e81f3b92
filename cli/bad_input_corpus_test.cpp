// Issue 13, deliverable 6: the bad-input corpus. Every case runs the real executable (under
// `timeout`, so a hang fails the case instead of the suite) and asserts
//   - the documented exit code (usage 2, bad input 3; a warning case exits 0),
//   - one line on stdout+stderr, starting "sagitta: error: " / "sagitta: usage error: ", naming
//     the file or option and the expected words, at most 400 characters (values clipped to 80),
//   - nothing written: the output path does not exist afterwards (or, if it existed, is byte
//     for byte what it was), and every input is byte for byte what it was.
// The checked-in inputs are in testdata/bad_inputs/ (README there); the rest is derived from
// Winter's Table A.1 and the synth_default clip at test time. Case names say what each probes.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/test_util.h"

namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kBad = fs::path(SAGITTA_TESTDATA_DIR) / "bad_inputs";
const fs::path kA1 = fs::path(SAGITTA_TESTDATA_DIR) / "winter" / "winter_A1_raw_coordinates_cm.flat.csv";
const fs::path kA5 = fs::path(SAGITTA_TESTDATA_DIR) / "winter" / "winter_A5_reaction_forces_moments_grf.flat.csv";
const fs::path kClip = fs::path(SAGITTA_BINARY_DIR) / "testdata/synth_default/clip.mp4";
const std::string kMap = "ribcage=shoulder,hip=trochanter,knee=condyle,ankle=malleolus,met5=metatarsal";
#if defined(SAGITTA_SANITIZE_BUILD)
constexpr int kTimeoutS = 60;  // ASan + UBSan run the same cases 3-10x slower
#else
constexpr int kTimeoutS = 10;  // issue 13: each case <= 10 s, no hang
#endif

struct RunOutcome {
  int code = -1;
  std::string out;  // stdout + stderr
};

RunOutcome Sagitta(const std::string& args) {
  const sagitta::testing::RunResult r = sagitta::testing::RunSagitta(args, kTimeoutS);
  return {r.code, r.output};  // progress lines apart: a message is still one line
}

std::string Read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

// Content of every regular file under `p` (or of `p` itself), keyed by path.
std::map<std::string, std::string> Snapshot(const fs::path& p) {
  std::map<std::string, std::string> m;
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) {
    m[p.string()] = Read(p);
  } else if (fs::is_directory(p, ec)) {
    m[p.string() + "/"] = "";
    for (const auto& e : fs::recursive_directory_iterator(p)) {
      m[e.path().string()] = e.is_regular_file() ? Read(e.path()) : "";
    }
  }
  return m;
}

// One folder per process: CTest runs each test of this file as its own process, in parallel.
fs::path Root() { return fs::path(SAGITTA_BINARY_DIR) / "bad_input_corpus" / std::to_string(::getpid()); }

struct Case {
  std::string name;
  std::string args;
  int code;
  std::vector<std::string> expect;  // substrings of the message
  fs::path out;                     // output path that must stay as it was (absent, usually)
  std::vector<fs::path> inputs;     // must be unchanged
};

// Runs one case and checks all its properties.
void Check(const Case& c) {
  SCOPED_TRACE(c.name + ": sagitta " + c.args);
  std::map<std::string, std::string> before_out = Snapshot(c.out);
  std::vector<std::map<std::string, std::string>> before_in;
  for (const fs::path& p : c.inputs) before_in.push_back(Snapshot(p));
  const RunOutcome r = Sagitta(c.args);
  ASSERT_NE(r.code, -1) << "killed after " << kTimeoutS << " s (a hang) or crashed";
  EXPECT_EQ(r.code, c.code) << r.out;
  if (c.code != 0) {
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_LE(r.out.size(), 420u) << r.out;
    EXPECT_THAT(r.out, ::testing::StartsWith(c.code == 2 ? "sagitta: usage error: " : "sagitta: error: "));
    EXPECT_THAT(r.out, ::testing::Not(HasSubstr("internal")));
  }
  for (const std::string& e : c.expect) EXPECT_THAT(r.out, HasSubstr(e));
  if (!c.out.empty()) {
    EXPECT_EQ(Snapshot(c.out), before_out) << "the output path was written";
  }
  for (std::size_t i = 0; i < c.inputs.size(); ++i) {
    EXPECT_EQ(Snapshot(c.inputs[i]), before_in[i]) << c.inputs[i] << " was modified";
  }
  // No staging directory is left beside the output.
  if (!c.out.empty() && fs::exists(c.out.parent_path())) {
    for (const auto& e : fs::directory_iterator(c.out.parent_path())) {
      EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr("sagitta-staging"))) << e.path();
    }
  }
}

// Shared, valid inputs: Winter's subject, a kinematics directory from Table A.1, forces from A.5.
class BadInputCorpus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    subject_ = Root() / "subject.yml";
    Write(subject_, "mass_kg: 56.7\nheight_m: 1.56\n");
    kin_ = Root() / "kin";
    const RunOutcome k = Sagitta("kinematics " + kA1.string() + " --map " + kMap + " --subject " + subject_.string() +
                          " --anthropometry winter_appendix_a --out " + kin_.string());
    ASSERT_EQ(k.code, 0) << k.out;
    // forces.csv from A.5 (Winter's plate record at the kinematic rate, lab frame).
    std::ifstream a5(kA5);
    std::string line;
    std::getline(a5, line);
    std::ostringstream f;
    f << "time_s,fx_N,fy_N,cop_x_m\n";
    std::ostringstream flipped, mm;
    flipped << "time_s,fx_N,fy_N,cop_x_m\n";
    mm << "time_s,fx_N,fy_N,cop_x_m\n";
    std::ostringstream partial;
    partial << "time_s,fx_N,fy_N,cop_x_m\n";
    int row = 0;
    while (std::getline(a5, line)) {
      std::vector<std::string> c;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) c.push_back(cell);
      // state,frame,time_s,foot_ground_Rx_N,foot_ground_Ry_N,...,foot_ground_copx_m (index 7)
      f << c[2] << "," << c[3] << "," << c[4] << "," << c[7] << "\n";
      flipped << c[2] << "," << c[3] << ",-" << c[4] << "," << c[7] << "\n";
      mm << c[2] << "," << c[3] << "," << c[4] << "," << std::stod(c[7]) * 1000 << "\n";
      if (row >= 20 && row < 60) partial << c[2] << "," << c[3] << "," << c[4] << "," << c[7] << "\n";
      ++row;
    }
    forces_ = Root() / "forces.csv";
    Write(forces_, f.str());
    Write(Root() / "forces_flipped.csv", flipped.str());
    Write(Root() / "forces_mm.csv", mm.str());
    Write(Root() / "forces_partial.csv", partial.str());
  }

  static void TearDownTestSuite() { fs::remove_all(Root()); }

  static std::string Dyn(const fs::path& forces, const fs::path& out, const std::string& extra = "",
                         const fs::path& kin = kin_, const fs::path& subject = subject_) {
    return "dynamics --kinematics " + kin.string() + " --forces " + forces.string() + " --subject " +
           subject.string() + " --out " + out.string() + extra;
  }
  static std::string Kin(const fs::path& lm, const fs::path& out, const std::string& extra = " --map " + kMap,
                         const fs::path& subject = subject_) {
    return "kinematics " + lm.string() + extra + " --subject " + subject.string() + " --out " + out.string();
  }

  static fs::path subject_, kin_, forces_;
};
fs::path BadInputCorpus::subject_, BadInputCorpus::kin_, BadInputCorpus::forces_;

TEST_F(BadInputCorpus, TheValidInputsPass) {
  // The corpus' base inputs are valid: every case below changes one thing.
  const fs::path out = Root() / "valid_dyn";
  const RunOutcome r = Sagitta(Dyn(forces_, out));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "dynamics.json"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("warning"))) << r.out;
}

TEST_F(BadInputCorpus, OutputPaths) {
  const fs::path d = Root() / "outputs";
  fs::create_directories(d / "trial");
  fs::copy_file(kA1, d / "trial" / "landmarks_cm.csv", fs::copy_options::overwrite_existing);
  Write(d / "busy" / "notes.txt", "my notes\n");
  Write(d / "a_file", "x\n");
  Write(d / "calib.yml", "%YAML:1.0\n---\nmine: 1\n");
  const fs::path lm = d / "trial" / "landmarks_cm.csv";
  const std::vector<Case> cases = {
      {"kinematics --out is the input's folder", Kin(lm, d / "trial"), 3, {"trial", "contains the input"}, d / "trial", {lm}},
      {"kinematics --out is the input file", Kin(lm, lm), 3, {"names an input"}, lm, {lm}},
      {"kinematics --out non-empty", Kin(lm, d / "busy"), 3, {"busy: output directory is not empty", "--force"}, d / "busy", {lm}},
      {"dynamics --out is the kinematics dir", Dyn(forces_, kin_), 3, {"names an input"}, kin_, {forces_}},
      {"dynamics --out inside the kinematics dir", Dyn(forces_, kin_ / "dyn"), 3, {"inside the input folder"}, kin_, {forces_}},
      {"dynamics --out contains the forces", Dyn(forces_, Root()), 3, {"contains the input"}, Root() / "valid_dyn", {forces_}},
      {"synth --out is a file", "synth --out " + (d / "a_file").string(), 3, {"a_file", "not a directory"}, d / "a_file", {}},
      {"calibrate --out exists", "calibrate --intrinsics " + (d / "trial").string() + " --square 0.04 --out " +
                                     (d / "calib.yml").string(), 3, {"calib.yml: exists", "--force"}, d / "calib.yml", {d / "trial"}},
      {"calibrate --out inside the views folder", "calibrate --intrinsics " + (d / "trial").string() +
                                                      " --square 0.04 --out " + (d / "trial" / "c.yml").string(),
       3, {"inside the input folder"}, d / "trial", {}},
      {"run --out holds the video", "run " + kClip.string() + " --calib " + (d / "calib.yml").string() + " --subject " +
                                         subject_.string() + " --out " + kClip.parent_path().string(),
       3, {"contains the input"}, kClip.parent_path() / "run.json", {kClip}},
  };
  for (const Case& c : cases) Check(c);
}

TEST_F(BadInputCorpus, ForceReplacesOnlyOwnedFilesAndFailuresKeepTheOldOutputs) {
  const fs::path out = Root() / "forced";
  ASSERT_EQ(Sagitta(Dyn(forces_, out)).code, 0);
  Write(out / "notes.txt", "mine\n");
  Write(out / "joint_loads_cycles.csv", "stale\n");
  // A failing forced run leaves the previous complete outputs as they were.
  Check({"failing --force run", Dyn(Root() / "forces_flipped.csv", out, " --force"), 3, {"negative in contact"}, out, {}});
  // A successful forced run replaces what dynamics owns and keeps the user's file.
  const RunOutcome r = Sagitta(Dyn(forces_, out, " --force"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("kept 1 file(s) sagitta does not own, e.g. 'notes.txt'"));
  EXPECT_EQ(Read(out / "notes.txt"), "mine\n");
  EXPECT_NE(Read(out / "joint_loads_cycles.csv"), "stale\n");
}

TEST_F(BadInputCorpus, Csvs) {
  const fs::path d = Root() / "csv";
  fs::create_directories(d);
  // A 2 MB cell: echoed clipped to 80 characters.
  std::string big = Read(kA1);
  big.insert(big.find('\n', big.find('\n') + 1) - 1, std::string(2'000'000, '7'));
  Write(d / "big_cell.csv", big);
  // Winter's file in seconds -> milliseconds, -> nanosecond steps, and cm values in _m columns as mm.
  auto transform = [&](const std::string& name, auto f) {
    std::ifstream in(kA1);
    std::ostringstream o;
    std::string line;
    std::getline(in, line);
    o << f(line, true) << "\n";
    while (std::getline(in, line)) o << f(line, false) << "\n";
    Write(d / name, o.str());
    return d / name;
  };
  auto cells = [](const std::string& line) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) c.push_back(x);
    return c;
  };
  auto join = [](const std::vector<std::string>& c) {
    std::string s;
    for (const auto& x : c) s += (s.empty() ? "" : ",") + x;
    return s;
  };
  const fs::path ms = transform("ms.csv", [&](const std::string& l, bool h) {
    if (h) return l;
    auto c = cells(l);
    c[1] = std::to_string(std::stod(c[1]) * 1000);
    return join(c);
  });
  const fs::path ns = transform("ns.csv", [&](const std::string& l, bool h) {
    if (h) return l;
    auto c = cells(l);
    char t[32];
    std::snprintf(t, sizeof t, "%.12g", std::stod(c[0]) * 1e-9);
    c[1] = t;
    return join(c);
  });
  const fs::path mm = transform("mm_in_m.csv", [&](const std::string& l, bool h) {
    auto c = cells(l);
    for (std::size_t i = 2; i < c.size(); ++i) {
      if (h) {
        c[i].replace(c[i].size() - 2, 2, "m");
      } else {
        c[i] = std::to_string(std::stod(c[i]) * 10);
      }
    }
    return join(c);
  });
  const fs::path o = d / "out";
  const std::vector<Case> cases = {
      {"UTF-8 BOM", Kin(kBad / "bom.csv", o), 3, {"bom.csv:1:", "byte-order mark"}, o, {}},
      {"semicolons and decimal commas", Kin(kBad / "semicolon_decimal_comma.csv", o), 3,
       {"semicolon_decimal_comma.csv:1:", "';'", "decimal"}, o, {}},
      {"decimal commas in a comma CSV", Kin(kBad / "decimal_comma.csv", o), 3,
       {"decimal_comma.csv:2:", "decimal comma"}, o, {}},
      {"quoted cells", Kin(kBad / "quoted.csv", o), 3, {"quoted.csv:2:", "quoted"}, o, {}},
      {"2 MB cell", Kin(d / "big_cell.csv", o), 3, {"big_cell.csv:2:", "2000", "..."}, o, {d / "big_cell.csv"}},
      {"times in ms", Kin(ms, o), 3, {"ms.csv: column 'time_s'", "milliseconds"}, o, {ms}},
      {"1 ns steps", Kin(ns, o), 3, {"ns.csv: column 'time_s'", "above 2000 Hz"}, o, {ns}},
      {"mm in _m columns", Kin(mm, o), 3, {"mm_in_m.csv:", "millimetres"}, o, {mm}},
      {"swapped column map", Kin(kA1, o, " --map ribcage=trochanter,hip=shoulder,knee=condyle,ankle=malleolus,met5=metatarsal"),
       3, {"out of body order", "swapped --map"}, o, {kA1}},
      {"no time column", Kin(kBad / "time_ms_column.csv", o), 3, {"time_ms", "seconds"}, o, {}},
      {"empty file", Kin(kBad / "empty.csv", o), 3, {"empty.csv: empty file"}, o, {}},
      {"binary file", Kin(kBad / "binary.csv", o), 3, {"binary.csv:1:", "binary data, not a CSV text file"}, o, {}},
      {"forces in 1 ns steps", Dyn(kBad / "forces_ns.csv", o), 3, {"forces_ns.csv: column 'time_s'", "above 20000 Hz"}, o, {}},
      {"forces missing column", Dyn(kBad / "forces_no_fy.csv", o), 3, {"forces_no_fy.csv:1:", "fy_N"}, o, {}},
  };
  for (const Case& c : cases) Check(c);
}

TEST_F(BadInputCorpus, SubjectYaml) {
  const fs::path o = Root() / "yaml_out";
  const fs::path lm = kA1;
  const std::vector<std::pair<std::string, std::vector<std::string>>> files = {
      {"misspelt_key.yml", {"unknown field 'mas_kg'", "did you mean 'mass_kg'?"}},
      {"duplicate_key.yml", {"field 'mass_kg' given twice"}},
      {"unknown_segment.yml", {"unknown segment 'segments.wing'"}},
      {"same_landmarks.yml", {"proximal and distal are both 'trochanter'"}},
      {"huge_segment_mass.yml", {"segments.thigh.mass_kg", "more than 56.7 kg"}},
      {"invalid.yml", {"invalid YAML at line"}},
      {"height_cm.yml", {"height_m", "centimetres?"}},
  };
  for (const auto& [file, expect] : files) {
    std::vector<std::string> e = expect;
    e.push_back(file);
    Check({"subject " + file, Kin(lm, o, " --map " + kMap, kBad / file), 3, e, o, {kBad / file}});
    Check({"dynamics subject " + file, Dyn(forces_, o, "", kin_, kBad / file), 3, e, o, {kBad / file}});
  }
  Check({"missing subject file", Kin(lm, o, " --map " + kMap, Root() / "no_such.yml"), 3, {"--subject", "no_such.yml"}, o, {}});
}

TEST_F(BadInputCorpus, ForcesAndKinematicsDirectory) {
  const fs::path o = Root() / "forces_out";
  // The same trial with twice the body mass: the kinematics' segment masses say 56.7 kg.
  Write(Root() / "subject_heavy.yml", "mass_kg: 113.4\nheight_m: 1.56\n");
  // A kinematics directory whose kinematics.json comes from another (shorter) trial.
  const fs::path mixed = Root() / "kin_mixed";
  fs::remove_all(mixed);
  fs::copy(kin_, mixed, fs::copy_options::recursive);
  {
    std::ifstream in(kA1);
    std::ostringstream s;
    std::string line;
    for (int i = 0; i < 60 && std::getline(in, line); ++i) s << line << "\n";
    Write(Root() / "short_a1.csv", s.str());
    const RunOutcome k = Sagitta(Kin(Root() / "short_a1.csv", Root() / "kin_short", " --map " + kMap + " --force"));
    ASSERT_EQ(k.code, 0) << k.out;
    fs::copy_file(Root() / "kin_short" / "kinematics.json", mixed / "kinematics.json", fs::copy_options::overwrite_existing);
  }
  const std::vector<Case> cases = {
      {"Fy sign flipped", Dyn(Root() / "forces_flipped.csv", o), 3, {"forces_flipped.csv: column 'fy_N'", "sign flipped?"}, o, {}},
      {"COP in mm", Dyn(Root() / "forces_mm.csv", o), 3, {"forces_mm.csv:", "cop_x_m", "millimetres?"}, o, {}},
      {"no overlap", Dyn(forces_, o, " --force-time-offset 100"), 3, {"forces.csv", "no overlap"}, o, {}},
      {"subject mass vs kinematics", Dyn(forces_, o, "", kin_, Root() / "subject_heavy.yml"), 3,
       {"subject_heavy.yml: field 'mass_kg' = 113.4", "scaled for 56.7"}, o, {}},
      {"kinematics.json from another trial", Dyn(forces_, o, "", mixed), 3, {"rows but", "different runs"}, o, {mixed}},
      {"force cut-off above Nyquist", Dyn(forces_, o, " --force-cutoff 1000"), 3, {"--force-cutoff", "Nyquist"}, o, {}},
  };
  for (const Case& c : cases) Check(c);
  // Partial overlap: a warning, exit 0.
  const fs::path po = Root() / "partial_out";
  fs::remove_all(po);
  const RunOutcome r = Sagitta(Dyn(Root() / "forces_partial.csv", po));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("sagitta: warning: " + (Root() / "forces_partial.csv").string() + ": the forces cover"));
}

// `sagitta run` makes the same plausibility checks as the stage commands (issue 13 item 3): on the
// sample clip, forces with Fy sign-flipped are an error after the kinematics, and nothing is
// written; forces covering part of the clip are a warning in the report and run.json.
TEST_F(BadInputCorpus, RunChecksForcesLikeTheDynamicsCommand) {
  const fs::path d = fs::path(SAGITTA_BINARY_DIR) / "testdata/synth_default";
  std::ifstream in(d / "forces.csv");
  std::string line;
  std::getline(in, line);
  std::ostringstream flipped, partial;
  flipped << line << "\n";
  partial << line << "\n";
  for (int row = 0; std::getline(in, line); ++row) {  // time_s,fx_N,fy_N,cop_x_m
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    ASSERT_EQ(c.size(), 4u) << line;
    flipped << c[0] << "," << c[1] << "," << (c[2] == "0" ? "0" : "-" + c[2]) << "," << c[3] << "\n";
    if (row < 2000) partial << line << "\n";  // the first 2 s of the 4 s clip (1 kHz)
  }
  Write(Root() / "run_forces_flipped.csv", flipped.str());
  Write(Root() / "run_forces_partial.csv", partial.str());
  auto run = [&](const fs::path& forces, const fs::path& out) {
    return "run " + (d / "clip.mp4").string() + " --calib-images " + (d / "calib/views").string() +
           " --board 9x6 --square 0.04 --plane " + (d / "calib/plane.png").string() +
           " --plane-square 0.12 --origin 2.02,1.1 --subject " +
           (d / "subject.yml").string() + " --forces " + forces.string() + " --no-overlays --quiet --out " + out.string();
  };
  const fs::path o = Root() / "run_out";
  Check({"run: Fy sign flipped", run(Root() / "run_forces_flipped.csv", o), 3,
         {"run_forces_flipped.csv: column 'fy_N'", "sign flipped?"}, o, {d}});

  const fs::path po = Root() / "run_partial";
  fs::remove_all(po);
  const RunOutcome r = Sagitta(run(Root() / "run_forces_partial.csv", po));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(po / "run.json"));
  bool warned = false;
  for (const auto& w : j.at("warnings")) warned |= w.get<std::string>().find("the forces cover") != std::string::npos;
  EXPECT_TRUE(warned) << j.at("warnings").dump();
}

TEST_F(BadInputCorpus, OptionsAndUsage) {
  const fs::path o = Root() / "opt_out";
  const std::vector<Case> cases = {
      {"--cutoff 1e-7", Kin(kA1, o, " --map " + kMap + " --cutoff 1e-7"), 3, {"--cutoff", "record length"}, o, {}},
      {"--cutoff 1e-9", Kin(kA1, o, " --map " + kMap + " --cutoff 1e-9"), 3, {"--cutoff", "record length"}, o, {}},
      {"--cutoff above Nyquist", Kin(kA1, o, " --map " + kMap + " --cutoff 40"), 3, {"--cutoff", "Nyquist"}, o, {}},
      {"--cutoff not a number", Kin(kA1, o, " --map " + kMap + " --cutoff abc"), 3, {"--cutoff", "abc"}, o, {}},
      {"--max-cutoff above Nyquist", Kin(kA1, o, " --map " + kMap + " --max-cutoff 100"), 3, {"--max-cutoff", "Nyquist"}, o, {}},
      {"missing landmarks file", Kin(Root() / "none.csv", o), 3, {"none.csv"}, o, {}},
      {"kinematics without --subject", "kinematics " + kA1.string() + " --out " + o.string(), 2, {"--subject"}, o, {}},
      {"run without --calib", "run " + kClip.string() + " --subject " + subject_.string() + " --out " + o.string(), 2,
       {"--calib"}, o, {}},
      {"run without a video", "run --out " + o.string(), 2, {"VIDEO"}, o, {}},
      {"unknown option", "dynamics --kinematics x --forces y --subject z --out " + o.string() + " --frobnicate", 2,
       {"--frobnicate"}, o, {}},
      {"synth --fps 7", "synth --fps 7 --out " + o.string(), 3, {"fps"}, o, {}},
      {"track --rate abc", "track " + kClip.string() + " --rate abc --out " + o.string(), 3, {"rate", "abc"}, o, {}},
      {"--force-cutoff bad", Dyn(forces_, o, " --force-cutoff -3"), 3, {"force-cutoff"}, o, {}},
  };
  for (const Case& c : cases) Check(c);
}

TEST_F(BadInputCorpus, CalibrationFiles) {
  const fs::path o = Root() / "calib_out";
  const std::vector<Case> cases = {
      {"calibration: not FileStorage", "track " + kClip.string() + " --calib " + (kBad / "calib_garbage.yml").string() +
                                           " --out " + o.string(), 3, {"calib_garbage.yml"}, o, {}},
      {"calibration: OpenCV parser's length_error (a fuzz finding)", "track " + kClip.string() + " --calib " +
                                                                        (kBad / "calib_opencv_length_error.yml").string() +
                                                                        " --out " + o.string(),
       3, {"calib_opencv_length_error.yml:4:", "not a YAML calibration file"}, o, {}},
      {"calibration: a matrix OpenCV would allocate 48 GB for (a fuzz finding)", "track " + kClip.string() +
                                                                                    " --calib " + (kBad / "calib_huge_matrix.yml").string() +
                                                                                    " --out " + o.string(),
       3, {"calib_huge_matrix.yml:15:", "not a YAML calibration file"}, o, {}},
      {"calibration: NUL bytes on which OpenCV's parser never returned (a fuzz finding)",
       "track " + kClip.string() + " --calib " + (kBad / "calib_nul_bytes.yml").string() + " --out " + o.string(), 3,
       {"calib_nul_bytes.yml:2:", "not printable ASCII"}, o, {}},
      {"calibration: a second YAML directive on which OpenCV's parser never returned (a fuzz finding)",
       "track " + kClip.string() + " --calib " + (kBad / "calib_second_directive.yml").string() + " --out " + o.string(),
       3, {"calib_second_directive.yml:2:", "the second line must be ---"}, o, {}},
      {"calibration: numbers continuing a value that is not a list, on which OpenCV's parser never returned (a fuzz finding)",
       "track " + kClip.string() + " --calib " + (kBad / "calib_continued_scalar.yml").string() + " --out " + o.string(),
       3, {"calib_continued_scalar.yml:4:", "outside a [ ] list"}, o, {}},
      {"calibration: no camera matrix", "track " + kClip.string() + " --calib " + (kBad / "calib_no_matrix.yml").string() +
                                            " --out " + o.string(), 3, {"calib_no_matrix.yml", "camera_matrix"}, o, {}},
      {"calibration: size of another camera", "track " + kClip.string() + " --calib " +
                                                  (fs::path(SAGITTA_TESTDATA_DIR) / "opencv_calib_left/left_intrinsics.yml").string() +
                                                  " --out " + o.string(), 3, {"640"}, o, {}},
  };
  for (const Case& c : cases) Check(c);
}

TEST_F(BadInputCorpus, Videos) {
  const fs::path d = Root() / "video";
  fs::create_directories(d);
  Write(d / "not_a_video.mp4", "this is text, not a video\n");
  // A --labels row for frame 0 of the clip from its truth, with shoulder and malleolus swapped.
  {
    std::ifstream truth(kClip.parent_path() / "truth_px.csv");
    std::string h, r0;
    std::getline(truth, h);
    std::getline(truth, r0);
    std::vector<std::string> hc, rc;
    std::stringstream hs(h), rs(r0);
    for (std::string x; std::getline(hs, x, ',');) hc.push_back(x);
    for (std::string x; std::getline(rs, x, ',');) rc.push_back(x);
    std::map<std::string, std::string> v;
    for (std::size_t i = 0; i < hc.size() && i < rc.size(); ++i) v[hc[i]] = rc[i];
    std::ostringstream lab;
    lab << "frame,time_s";
    const char* names[] = {"shoulder", "trochanter", "condyle", "malleolus", "heel", "metatarsal"};
    for (const char* n : names) lab << "," << n << "_x_px," << n << "_y_px";
    lab << "\n" << v["frame"] << "," << v["time_s"];
    for (const char* n : names) {
      const std::string src = std::string(n) == "shoulder" ? "malleolus" : (std::string(n) == "malleolus" ? "shoulder" : n);
      lab << "," << v[src + "_x_px"] << "," << v[src + "_y_px"];
    }
    lab << "\n";
    Write(d / "labels_swapped.csv", lab.str());
  }
  const fs::path o = d / "out";
  const std::vector<Case> cases = {
      {"text named .mp4", "track " + (d / "not_a_video.mp4").string() + " --out " + o.string(), 3,
       {"not_a_video.mp4", "cannot open as a video"}, o, {d / "not_a_video.mp4"}},
      {"missing video", "track " + (d / "none.mp4").string() + " --out " + o.string(), 3, {"none.mp4"}, o, {}},
      {"--labels swapped", "track " + kClip.string() + " --labels " + (d / "labels_swapped.csv").string() + " --out " +
                               o.string(), 3, {"labels_swapped.csv", "body order", "--labels"}, o, {kClip}},
  };
  for (const Case& c : cases) Check(c);
}

// A clip cut to 55 % of its bytes (moov atom first): processed as what it holds, with a warning
// in track.json and on stderr; --strict makes it an error. Rotation metadata is honoured.
TEST_F(BadInputCorpus, TruncatedAndRotatedVideos) {
  const fs::path d = Root() / "video2";
  fs::create_directories(d);
  const fs::path fast = d / "faststart.mp4", cut = d / "cut.mp4", phone = d / "phone.mp4";
  ASSERT_EQ(std::system(("ffmpeg -v error -y -i " + kClip.string() + " -c copy -movflags +faststart " + fast.string()).c_str()), 0);
  const std::string bytes = Read(fast);
  Write(cut, bytes.substr(0, bytes.size() * 55 / 100));
  Check({"truncated --strict", "track " + cut.string() + " --strict --out " + (d / "strict").string(), 3,
         {"cut.mp4: the video stream ends after", "--strict"}, d / "strict", {cut}});
  const RunOutcome r = Sagitta("track " + cut.string() + " --out " + (d / "lenient").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("sagitta: warning: " + cut.string() + ": the video stream ends after"));
  nlohmann::json j;
  std::ifstream(d / "lenient" / "track.json") >> j;
  EXPECT_TRUE(j["video_timing"]["truncated"].get<bool>());
  EXPECT_EQ(j["warnings"].size(), 1u);
  EXPECT_LT(j["frames"].get<int>(), 70);  // the 100-frame clip cut to about half

  // Phone clip: frames stored rotated 90 deg counter-clockwise, display matrix says rotate 90 deg
  // clockwise back: sagitta must see (and track) the upright 1280x720 walk.
  // (FFmpeg 5.1 writes the display matrix from `rotate` only when stream-copying.)
  const fs::path stored = d / "stored_ccw.mp4";
  ASSERT_EQ(std::system(("ffmpeg -v error -y -i " + kClip.string() + " -vf transpose=2 -c:v libx264 -crf 16 -preset ultrafast " +
                         stored.string()).c_str()), 0);
  ASSERT_EQ(std::system(("ffmpeg -v error -y -i " + stored.string() + " -c copy -metadata:s:v:0 rotate=90 " +
                         phone.string()).c_str()), 0);
  const RunOutcome p = Sagitta("track " + phone.string() + " --out " + (d / "phone_out").string());
  ASSERT_EQ(p.code, 0) << p.out;
  std::ifstream(d / "phone_out" / "track.json") >> j;
  EXPECT_EQ(j["video_rotation_deg"].get<int>() % 180, 90);
  EXPECT_EQ(j["image_width"].get<int>(), 1280);
  EXPECT_EQ(j["image_height"].get<int>(), 720);
  EXPECT_EQ(j["walking_direction"], "left_to_right");  // upright, not upside down (that would mirror x)
  EXPECT_THAT(p.out, ::testing::Not(HasSubstr("warning"))) << p.out;
}

}  // namespace
