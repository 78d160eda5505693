#include "brickfit/testing/synthetic.hpp"

#include <cmath>
#include <limits>
#include <random>

namespace brickfit::test {

Eigen::Isometry3d brick_on_ground(const Brick& brick, double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, brick.height / 2);
  return T;
}

Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Frame render(const CameraIntrinsics& camera, const Brick& brick,
             const Eigen::Isometry3d& T_world_camera, const Eigen::Isometry3d& T_world_brick,
             double depth_sigma, unsigned seed) {
  Frame f;
  f.rgb = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(110, 120, 100));
  f.depth = cv::Mat(camera.height, camera.width, CV_32FC1,
                    cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  f.T_camera_brick = T_world_camera.inverse() * T_world_brick;
  const Eigen::Isometry3d T_brick_camera = f.T_camera_brick.inverse();
  const Eigen::Vector3d half(brick.length / 2, brick.width / 2, brick.height / 2);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, depth_sigma);

  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d d_c((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      // Ray parameter t is the depth, since d_c has z = 1.
      double t_best = std::numeric_limits<double>::infinity();
      cv::Vec3b colour;
      // The brick: slab test in its frame.
      const Eigen::Vector3d o = T_brick_camera.translation();
      const Eigen::Vector3d d = T_brick_camera.linear() * d_c;
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      int axis = -1;
      bool hit = true;
      for (int i = 0; i < 3 && hit; ++i) {
        if (std::abs(d[i]) < 1e-12) {
          hit = std::abs(o[i]) <= half[i];
          continue;
        }
        double ta = (-half[i] - o[i]) / d[i], tb = (half[i] - o[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) { t0 = ta; axis = i; }
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && axis >= 0 && t0 > 0.0) {
        t_best = t0;
        const unsigned char shade[3] = {210, 170, 130};  // a different shade per face axis
        colour = cv::Vec3b(shade[axis], static_cast<unsigned char>(shade[axis] / 12),
                           static_cast<unsigned char>(shade[axis] / 10));
      }
      // The ground, z = 0 in the world.
      const Eigen::Vector3d ow = T_world_camera.translation();
      const Eigen::Vector3d dw = T_world_camera.linear() * d_c;
      if (dw.z() < -1e-9) {
        const double tg = -ow.z() / dw.z();
        if (tg > 0.0 && tg < t_best) {
          t_best = tg;
          colour = cv::Vec3b(120, 125, 110);
        }
      }
      if (std::isfinite(t_best)) {
        f.rgb.at<cv::Vec3b>(v, u) = colour;
        f.depth.at<float>(v, u) = static_cast<float>(t_best + (depth_sigma > 0 ? noise(rng) : 0.0));
      }
    }
  }
  return f;
}

Frame thesis_frame(const Brick& brick, double yaw, double distance, double depth_sigma,
                   unsigned seed, Eigen::Isometry3d* T_world_camera_out) {
  const CameraIntrinsics camera;
  const Eigen::Isometry3d T_world_camera =
      camera_looking_at(Eigen::Vector3d(0, 0, 0.70), Eigen::Vector3d(distance, 0, 0));
  if (T_world_camera_out) *T_world_camera_out = T_world_camera;
  return render(camera, brick, T_world_camera, brick_on_ground(brick, distance, 0.0, yaw),
                depth_sigma, seed);
}

}  // namespace brickfit::test
