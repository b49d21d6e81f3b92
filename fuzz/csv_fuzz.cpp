// libFuzzer target for the strict CSV parser: any byte string must either parse or throw
// InputError — never crash, hang or throw anything else.
//   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSAGITTA_FUZZ=ON
//   cmake --build build-fuzz --target csv_fuzz && ./build-fuzz/fuzz/csv_fuzz -max_total_time=60
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/csv.h"
#include "core/error.h"
#include "core/landmark_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sagitta::TimeSeries ts = sagitta::ParseTimeSeriesCsv(text, "fuzz.csv");
    (void)sagitta::FormatTimeSeriesCsv(ts);
    (void)sagitta::LandmarkTableFromTimeSeries(ts, "fuzz.csv");
  } catch (const sagitta::InputError&) {
  }
  return 0;
}
