#include "brickfit/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {
void require_positive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("CameraIntrinsics.") + name +
                                ": expected a finite positive number, got " + std::to_string(value));
  }
}
}  // namespace

void CameraIntrinsics::validate() const {
  require_positive("fx", fx);
  require_positive("fy", fy);
  require_positive("width", width);
  require_positive("height", height);
  if (!std::isfinite(cx)) throw std::invalid_argument("CameraIntrinsics.cx: expected a finite number");
  if (!std::isfinite(cy)) throw std::invalid_argument("CameraIntrinsics.cy: expected a finite number");
}

bool project_box_corners(const CameraIntrinsics& camera, const Eigen::Vector3d& half_size,
                         const Eigen::Isometry3d& T_camera_box, double min_depth,
                         std::array<Eigen::Vector2d, 8>& uv) {
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? half_size.x() : -half_size.x(), (i & 2) ? half_size.y() : -half_size.y(),
                                 (i & 4) ? half_size.z() : -half_size.z());
    const Eigen::Vector3d p = T_camera_box * corner;
    if (!(p.z() >= min_depth)) return false;
    uv[i] = camera.project(p);
  }
  return true;
}

}  // namespace brickfit
