#include "kinematics/pixel_input.h"

#include "core/error.h"

namespace sagitta {

LandmarkTable LandmarksPixelToLab(const LandmarkTable& px, const CameraModel& model,
                                  const std::string& calib_source) {
  if (px.unit != "px") throw InputError(Cat("landmarks: unit '", px.unit, "', expected px for --calib"));
  if (!model.has_plane) {
    throw InputError(Cat(calib_source, ": no walking-plane homography (calibrate with the plane image)"));
  }
  LandmarkTable out = px;
  out.unit = std::string(1, 'm');  // (not = "m": GCC 12 -Wrestrict false positive)
  for (Landmark l : kAllLandmarks) {
    if (!px.Present(l)) continue;
    const int li = LandmarkIndex(l);
    std::vector<Eigen::Vector2d> pts(px.rows());
    for (std::size_t i = 0; i < px.rows(); ++i) pts[i] = {px.x[li][i], px.y[li][i]};
    const std::vector<Eigen::Vector2d> lab = PixelToLab(model, pts);
    for (std::size_t i = 0; i < px.rows(); ++i) {
      out.x[li][i] = lab[i].x();
      out.y[li][i] = lab[i].y();
    }
  }
  return out;
}

}  // namespace sagitta
