#include "core/io.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace sagitta {
namespace fs = std::filesystem;

namespace {
fs::path TempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return dir / Cat(".", path.stem().string(), ".tmp-", ::getpid(), "-", counter++,
                   path.extension().string());
}
}  // namespace

void AtomicWriteWith(const fs::path& path,
                     const std::function<bool(const std::string& tmp_path)>& write) {
  const fs::path tmp = TempPathFor(path);
  bool ok = false;
  try {
    ok = write(tmp.string());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!ok || !fs::exists(tmp)) {
    fs::remove(tmp, ec);
    throw InputError(Cat("cannot write file ", path.string()));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(Cat("cannot write file ", path.string(), ": ", ec.message()));
  }
}

void AtomicWriteFile(const fs::path& path, std::string_view content) {
  AtomicWriteWith(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    return static_cast<bool>(out);
  });
}

std::string ReadTextFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(Cat(path.string(), ": is a directory, expected a file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(Cat(path.string(), ": cannot open file"));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(Cat(path.string(), ": read error"));
  return ss.str();
}

void WriteJsonFile(const fs::path& path, const nlohmann::json& j) {
  AtomicWriteFile(path, j.dump(2) + "\n");
}

nlohmann::json ReadJsonFile(const fs::path& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(Cat(path.string(), ": invalid JSON at byte ", e.byte));
  }
}

void EnsureDirectory(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(Cat(dir.string(), ": exists and is not a directory"));
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(Cat(dir.string(), ": cannot create directory: ", ec.message()));
}

}  // namespace sagitta
