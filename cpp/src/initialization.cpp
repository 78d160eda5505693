#include "brickfit/initialization.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <vector>

#include "brickfit/model.hpp"
#include "brickfit/pose.hpp"

namespace brickfit {

Eigen::Isometry3d default_T_world_camera(double pitch) {
  const double c = std::cos(pitch), s = std::sin(pitch);
  Eigen::Matrix3d R;
  // Columns: the camera's x (right), y (down), z (forward) in the world (x ahead, z up).
  R << 0, -s, c,  //
      -1, 0, 0,   //
      0, -c, -s;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

double initial_yaw(const Cloud& points_camera, const Eigen::Matrix3d& R_world_camera) {
  const Eigen::Matrix3f R = R_world_camera.cast<float>();
  // eq. (8): the points projected on the ground plane (world x, y).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points_camera) mean += (R * p.getVector3fMap()).head<2>().cast<double>();
  mean /= static_cast<double>(points_camera.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points_camera) {
    const Eigen::Vector2d d = (R * p.getVector3fMap()).head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  // eq. (9)-(10): the direction of most energy.
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(cov, Eigen::ComputeFullU);
  const Eigen::Vector2d v1 = svd.matrixU().col(0);
  return wrap_half_turn(std::atan2(v1.y(), v1.x()));
}

Eigen::Isometry3d initial_pose(const Cloud& points_camera, const Eigen::Matrix3d& R_world_camera,
                               double yaw, const Brick& brick, const ModelConfig& model) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // eq. (7)
  for (const auto& p : points_camera) mean += p.getVector3fMap().cast<double>();
  mean /= static_cast<double>(points_camera.size());

  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  T_camera_brick.linear() =
      R_world_camera.transpose() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_camera_brick.translation() = mean;

  // Where the visible faces' centroid sits relative to the centre, seen from this camera.
  Cloud faces;
  generate_model(brick, T_camera_brick, model, faces);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : faces) centroid += p.getVector3fMap().cast<double>();
  centroid /= static_cast<double>(faces.size());
  T_camera_brick.translation() = mean - T_camera_brick.linear() * centroid;

  // Along the brick's horizontal axes the top face spans the whole brick, so the middle of
  // the points' extent is the centre, whatever the pixel density; the mean is pulled towards
  // the near end by perspective (by 9 cm on a 1.2 m brick seen at 45 degrees from 2 m).
  const Eigen::Matrix3d R_brick_camera = T_camera_brick.linear().transpose();
  const Eigen::Vector3d origin = T_camera_brick.translation();
  std::vector<double> along[2];
  for (auto& v : along) v.reserve(points_camera.size());
  for (const auto& p : points_camera) {
    const Eigen::Vector3d q = R_brick_camera * (p.getVector3fMap().cast<double>() - origin);
    along[0].push_back(q.x());
    along[1].push_back(q.y());
  }
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    auto& v = along[axis];
    const size_t lo = v.size() / 100, hi = v.size() - 1 - v.size() / 100;  // 1st and 99th percentiles
    std::nth_element(v.begin(), v.begin() + lo, v.end());
    const double v_lo = v[lo];
    std::nth_element(v.begin(), v.begin() + hi, v.end());
    shift[axis] = 0.5 * (v_lo + v[hi]);
  }
  T_camera_brick.translation() += T_camera_brick.linear() * shift;
  return T_camera_brick;
}

}  // namespace brickfit
