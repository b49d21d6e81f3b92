// The run report: report.md (one page: what each stage measured, what was skipped) and plots/*.png
// (joint angles over time, with the truth when known; joint moments and powers with forces).
#pragma once

#include <filesystem>

namespace sagitta {

struct PipelineReport;

// Writes out/plots/*.png and out/report.md; returns the report's path.
std::filesystem::path WriteReport(const std::filesystem::path& out, const PipelineReport& report);

}  // namespace sagitta
