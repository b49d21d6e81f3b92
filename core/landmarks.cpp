#include "core/landmarks.h"

namespace sagitta {

std::optional<Landmark> ParseLandmark(std::string_view name) {
  for (Landmark l : kAllLandmarks) {
    if (LandmarkName(l) == name) return l;
  }
  return std::nullopt;
}

std::string LandmarkColumnX(Landmark l, std::string_view unit) {
  return std::string(LandmarkName(l)) + "_x_" + std::string(unit);
}
std::string LandmarkColumnY(Landmark l, std::string_view unit) {
  return std::string(LandmarkName(l)) + "_y_" + std::string(unit);
}

}  // namespace sagitta
