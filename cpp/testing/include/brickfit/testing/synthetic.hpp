// A tiny ray caster for the C++ tests and benchmarks: a brick on the ground seen by a pinhole
// RGB-D camera.
// (The Python tests use the pybullet renderer with the Kinect noise model instead.)
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"

namespace brickfit::test {

struct Frame {
  cv::Mat rgb;    // CV_8UC3, RGB
  cv::Mat depth;  // CV_32FC1, metres, NaN where no surface
  Eigen::Isometry3d T_camera_brick;
};

// T_world_brick of a brick lying flat on the ground (world z up) at (x, y) with the yaw.
Eigen::Isometry3d brick_on_ground(const Brick& brick, double x, double y, double yaw);
// T_world_camera of an optical-frame camera at eye looking at target (world z up).
Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

Frame render(const CameraIntrinsics& camera, const Brick& brick,
             const Eigen::Isometry3d& T_world_camera, const Eigen::Isometry3d& T_world_brick,
             double depth_sigma = 0.0, unsigned seed = 0);

// The thesis's detection set-up: camera 0.70 m high, brick on the ground `distance` ahead.
Frame thesis_frame(const Brick& brick, double yaw, double distance = 1.0,
                   double depth_sigma = 0.0015, unsigned seed = 0,
                   Eigen::Isometry3d* T_world_camera_out = nullptr);

}  // namespace brickfit::test
