#include "brickfit/pose.hpp"

#include <algorithm>
#include <cmath>

namespace brickfit {

Eigen::Matrix3d reference_attitude() {
  Eigen::Matrix3d C;
  // Columns: the brick's x, y, z axes in the level camera's frame.
  C << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return C;
}

Eigen::Isometry3d pose_to_transform(const Pose6& pose) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pose[3], Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(pose[5], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pose[4], Eigen::Vector3d::UnitY()))
                                .toRotationMatrix() *
                            reference_attitude();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = pose.head<3>();
  return T;
}

Pose6 transform_to_pose(const Eigen::Isometry3d& T_camera_brick) {
  // M = Rx(a) Rz(t) Ry(b). Its entries: M(0,1) = -sin t, M(1,1) = cos a cos t,
  // M(2,1) = sin a cos t, M(0,0) = cos t cos b, M(0,2) = cos t sin b.
  const Eigen::Matrix3d M = T_camera_brick.linear() * reference_attitude().transpose();
  const double theta = std::asin(std::clamp(-M(0, 1), -1.0, 1.0));
  const double alpha = std::atan2(M(2, 1), M(1, 1));
  const double beta = std::atan2(M(0, 2), M(0, 0));
  Pose6 pose;
  pose << T_camera_brick.translation(), alpha, beta, theta;
  return pose;
}

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

double wrap_half_turn(double a) {
  a = std::remainder(a, M_PI);  // [-pi/2, pi/2]
  return a <= -M_PI_2 ? a + M_PI : a;
}

Eigen::Isometry3d planar_transform(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double c = std::cos(yaw), s = std::sin(yaw);
  T.linear() << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  T.translation() << x, y, z;
  return T;
}

double planar_yaw(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

double long_axis_angle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  const double c = std::abs(R_a.col(0).dot(R_b.col(0)));
  return std::acos(std::clamp(c, 0.0, 1.0));
}

Pose6 pose_difference(const Pose6& a, const Pose6& b) {
  Pose6 d = a - b;
  d[3] = wrap_angle(d[3]);
  d[4] = wrap_half_turn(d[4]);
  d[5] = wrap_angle(d[5]);
  return d;
}

}  // namespace brickfit
