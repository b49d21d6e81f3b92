// The subject file (YAML): body mass and, optionally, explicit per-segment parameters that
// replace Winter's anthropometric table (see docs/formats.md).
//
//   mass_kg: 56.7
//   height_m: 1.56            # optional
//   segments:                 # optional; any subset
//     thigh: {proximal: trochanter, distal: condyle, length_m: 0.45, mass_kg: 6.85,
//             com_from_proximal_m: 0.195, inertia_kgm2: 0.145}
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace sagitta {

struct SegmentParameters {
  std::string proximal;  // landmark (or joint-centre) name at the proximal end
  std::string distal;    // landmark name at the distal end
  std::optional<double> length_m;
  std::optional<double> mass_kg;
  std::optional<double> com_from_proximal_m;  // along proximal -> distal; may be <= 0
  std::optional<double> inertia_kgm2;         // about the CM, sagittal axis
};

struct Subject {
  double mass_kg = 0.0;
  std::optional<double> height_m;
  std::map<std::string, SegmentParameters> segments;  // by segment name (hat, thigh, leg, foot, ...)
};

// Throws InputError naming the file and field for a missing/negative/non-numeric value.
Subject ReadSubjectYaml(const std::filesystem::path& path);
void WriteSubjectYaml(const std::filesystem::path& path, const Subject& subject);

}  // namespace sagitta
