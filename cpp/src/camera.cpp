#include "brickfit/camera.hpp"

#include <opencv2/imgproc.hpp>
#include <vector>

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

Silhouette box_silhouette(const CameraIntrinsics& camera, const Eigen::Vector3d& half_size,
                          const Eigen::Isometry3d& T_camera_box, double min_depth) {
  std::array<Eigen::Vector2d, 8> uv;
  if (!project_box_corners(camera, half_size, T_camera_box, min_depth, uv)) return {};
  std::vector<cv::Point2f> corners, hull;
  bool inside = true;
  for (const auto& p : uv) {
    corners.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    inside &= p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= camera.width - 0.5 && p.y() <= camera.height - 0.5;
  }
  cv::convexHull(corners, hull);
  const double area = cv::contourArea(hull);
  if (!(area > 0.0)) return {};
  if (inside) return {area, 1.0};  // every corner in the image: the hull too
  const float w = static_cast<float>(camera.width) - 0.5f, h = static_cast<float>(camera.height) - 0.5f;
  const std::vector<cv::Point2f> image{{-0.5f, -0.5f}, {w, -0.5f}, {w, h}, {-0.5f, h}};
  std::vector<cv::Point2f> clipped;
  const double in = cv::intersectConvexConvex(hull, image, clipped, true);
  return {area, std::min(1.0, std::max(0.0, in) / area)};
}

}  // namespace brickfit
