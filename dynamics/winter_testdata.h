// Test support (header-only, tests only): Winter's Appendix A tables from testdata/winter and the
// agreement figures used against them.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "core/time_series.h"

namespace sagitta::dynamics::testdata {

inline std::string WinterPath(const std::string& file) {
  return std::string(SAGITTA_TESTDATA_DIR) + "/winter/" + file;
}

// A flat Winter table (one header line; the `state` column holds text).
inline TimeSeries ReadWinter(const std::string& file) {
  CsvReadOptions o;
  o.text_suffixes = {"state"};
  return ReadTimeSeriesCsv(WinterPath(file), o);
}

// wn35b.txt (BMC's smoothed copy with all 8 markers, metres): columns time then x,y of
// ribcage, hip, knee (femoral epicondyle), fibula, ankle, heel, met5, toe.
struct Wn35b {
  std::vector<double> t;
  std::vector<std::vector<double>> xy;  // [row][16]
};
inline Wn35b ReadWn35b() {
  std::ifstream in(WinterPath("wn35b.txt"));
  SAGITTA_CHECK(in.good(), "cannot open wn35b.txt");
  Wn35b w;
  std::string line;
  for (int i = 0; i < 3; ++i) std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    double t;
    if (!(ss >> t)) continue;
    std::vector<double> row(16);
    for (double& v : row) ss >> v;
    w.t.push_back(t);
    w.xy.push_back(row);
  }
  return w;
}

struct Agreement {
  double r = 0.0;         // Pearson correlation
  double rms = 0.0;       // RMS difference, units of the curve
  double peak = 0.0;      // max |reference|
  double rms_frac() const { return peak > 0 ? rms / peak : 0.0; }
};

inline Agreement Compare(const std::vector<double>& got, const std::vector<double>& ref) {
  SAGITTA_CHECK(got.size() == ref.size() && !got.empty());
  const double n = static_cast<double>(got.size());
  double mg = 0, mr = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    mg += got[i] / n;
    mr += ref[i] / n;
  }
  double sgg = 0, srr = 0, sgr = 0, se = 0, peak = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    sgg += (got[i] - mg) * (got[i] - mg);
    srr += (ref[i] - mr) * (ref[i] - mr);
    sgr += (got[i] - mg) * (ref[i] - mr);
    se += (got[i] - ref[i]) * (got[i] - ref[i]);
    peak = std::max(peak, std::abs(ref[i]));
  }
  Agreement a;
  a.r = sgr / std::sqrt(sgg * srr);
  a.rms = std::sqrt(se / n);
  a.peak = peak;
  return a;
}

}  // namespace sagitta::dynamics::testdata
