// The six near-side skin-marker landmarks tracked by sagitta, top to bottom then heel -> toe.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace sagitta {

enum class Landmark : int {
  kShoulder = 0,    // glenohumeral joint (Winter: placed on the trochanter -> rib-cage line)
  kTrochanter = 1,  // greater trochanter (hip)
  kCondyle = 2,     // lateral femoral condyle / epicondyle (knee)
  kMalleolus = 3,   // lateral malleolus (ankle)
  kHeel = 4,        // posterior calcaneus
  kMetatarsal = 5,  // 5th metatarsal head
};

inline constexpr int kNumLandmarks = 6;

inline constexpr std::array<Landmark, kNumLandmarks> kAllLandmarks = {
    Landmark::kShoulder, Landmark::kTrochanter, Landmark::kCondyle,
    Landmark::kMalleolus, Landmark::kHeel, Landmark::kMetatarsal};

// Canonical names used in file columns: shoulder, trochanter, condyle, malleolus, heel, metatarsal.
inline constexpr std::array<std::string_view, kNumLandmarks> kLandmarkNames = {
    "shoulder", "trochanter", "condyle", "malleolus", "heel", "metatarsal"};

inline constexpr std::string_view LandmarkName(Landmark l) {
  return kLandmarkNames[static_cast<int>(l)];
}
inline constexpr int LandmarkIndex(Landmark l) { return static_cast<int>(l); }

// Parses a canonical landmark name; nullopt for anything else.
std::optional<Landmark> ParseLandmark(std::string_view name);

// Column names of the landmark CSV contract: "<landmark>_x_<unit>", "<landmark>_y_<unit>".
std::string LandmarkColumnX(Landmark l, std::string_view unit);
std::string LandmarkColumnY(Landmark l, std::string_view unit);

}  // namespace sagitta
