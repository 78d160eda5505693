// Frames for the microbenchmarks: the thesis's detection set-up (brick 1 m ahead of a camera
// 0.70 m high, yaw 30 degrees), ray-cast with 2 mm Gaussian depth noise, generated at start.
#pragma once

#include <vector>

#include "brickfit/testing/synthetic.hpp"

namespace brickfit::bench {

struct Scene {
  CameraIntrinsics camera;
  Eigen::Isometry3d T_world_camera;
  std::vector<test::Frame> frames;  // fresh noise in each
};

inline const Scene& scene(int width = 640, int frames = 8) {
  static std::vector<std::pair<std::pair<int, int>, Scene>> cache;
  for (const auto& [key, s] : cache) {
    if (key.first == width && key.second == frames) return s;
  }
  Scene s;
  const double scale = width / 640.0;
  s.camera = CameraIntrinsics{525.0 * scale, 525.0 * scale, (640 * scale - 1) / 2, (480 * scale - 1) / 2,
                              width, static_cast<int>(480 * scale)};
  const Brick brick = Brick::mbzirc("red");
  s.T_world_camera = test::camera_looking_at(Eigen::Vector3d(0, 0, 0.70), Eigen::Vector3d(1.0, 0, 0));
  for (int k = 0; k < frames; ++k) {
    s.frames.push_back(test::render(s.camera, brick, s.T_world_camera,
                                    test::brick_on_ground(brick, 1.0, 0.0, 30.0 * M_PI / 180.0),
                                    0.002, static_cast<unsigned>(k)));
  }
  cache.emplace_back(std::make_pair(width, frames), std::move(s));
  return cache.back().second;
}

}  // namespace brickfit::bench
