// File output that never leaves a half-written file that looks complete: everything is written
// to a temporary file in the same directory and renamed into place only when complete.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace sagitta {

// Writes `content` to `path` atomically (temp file + rename). Throws InputError naming the path
// when the directory is not writable.
void AtomicWriteFile(const std::filesystem::path& path, std::string_view content);

// Calls `write(tmp_path)` to produce the file under a temporary name that keeps the extension
// (so e.g. cv::imwrite picks the right format), then renames it to `path`. If `write` throws or
// returns false the temporary file is removed and an error is thrown.
void AtomicWriteWith(const std::filesystem::path& path,
                     const std::function<bool(const std::string& tmp_path)>& write);

// Reads a whole text file; InputError naming the path if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

// JSON metadata files (pretty-printed, keys sorted by nlohmann's std::map-backed object).
void WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& j);
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

// Creates `dir` (and parents) if needed; InputError if it exists as a file or cannot be made.
void EnsureDirectory(const std::filesystem::path& dir);

}  // namespace sagitta
