// Pinhole intrinsics of the RGB-D camera (colour and depth aligned, as the thesis assumes, sec. 3.1).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace brickfit {

// Intrinsics in pixels of a camera whose frame is OpenCV's optical frame:
// x right, y down, z forward (metres). A pixel (u, v) with depth z back-projects to
// ((u - cx) z / fx, (v - cy) z / fy, z).
struct CameraIntrinsics {
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  int width = 640;
  int height = 480;

  // Throws std::invalid_argument naming the field if a value is non-finite or non-positive.
  void validate() const;

  Eigen::Vector3f back_project(float u, float v, float z) const {
    return {(u - static_cast<float>(cx)) * z / static_cast<float>(fx),
            (v - static_cast<float>(cy)) * z / static_cast<float>(fy), z};
  }
  // Pixel coordinates of a point in the camera frame (z > 0 assumed).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
};

// The 8 corners (+-half_size on each axis, corner i at the + side of axis k when bit k of i
// is set) of a box at T_camera_box, in pixels; false if a corner is nearer than min_depth
// along the optical axis (or not finite), when uv is not complete.
bool project_box_corners(const CameraIntrinsics& camera, const Eigen::Vector3d& half_size,
                         const Eigen::Isometry3d& T_camera_box, double min_depth,
                         std::array<Eigen::Vector2d, 8>& uv);

// A box's silhouette: the area in pixels of its projected corners' convex hull, and the share
// of it inside the image (pixel centres at integers, the image's edges half a pixel out);
// {0, 0} when a corner is nearer than min_depth.
struct Silhouette {
  double area = 0.0;
  double in_image = 0.0;
};
Silhouette box_silhouette(const CameraIntrinsics& camera, const Eigen::Vector3d& half_size,
                          const Eigen::Isometry3d& T_camera_box, double min_depth = 0.05);

}  // namespace brickfit
