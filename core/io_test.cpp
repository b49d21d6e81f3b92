#include "core/io.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("sagitta_io_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Io, AtomicWriteReplacesAndLeavesNoTempFiles) {
  const fs::path d = TempDir("atomic");
  AtomicWriteFile(d / "a.txt", "first");
  AtomicWriteFile(d / "a.txt", "second");
  EXPECT_EQ(ReadTextFile(d / "a.txt"), "second");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(Io, FailedWriterLeavesNothingBehind) {
  const fs::path d = TempDir("failed");
  EXPECT_THROW(AtomicWriteWith(d / "out.png", [](const std::string& tmp) {
                 AtomicWriteFile(tmp, "partial");
                 throw ProcessingError("boom");
                 return true;
               }),
               ProcessingError);
  EXPECT_TRUE(fs::is_empty(d));
  EXPECT_THROW(AtomicWriteWith(d / "out.png", [](const std::string&) { return false; }), InputError);
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(Io, UnwritableDirectoryIsAnInputError) {
  EXPECT_THROW(AtomicWriteFile("/nonexistent_dir_sagitta/x.txt", "x"), InputError);
}

TEST(Io, JsonRoundTripAndParseError) {
  const fs::path d = TempDir("json");
  WriteJsonFile(d / "m.json", nlohmann::json{{"rms_px", 0.25}, {"views", 13}});
  const nlohmann::json j = ReadJsonFile(d / "m.json");
  EXPECT_DOUBLE_EQ(j["rms_px"].get<double>(), 0.25);
  AtomicWriteFile(d / "bad.json", "{\"a\": ");
  try {
    ReadJsonFile(d / "bad.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: invalid JSON"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sagitta
