// The six pose variables of the thesis's filter state (eq. 4): position and three angles
// of the brick in the camera frame, and the conversions to and from T_camera_brick.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace brickfit {

// Pose of the brick in the camera frame as [x, y, z, alpha, beta, theta] (metres, radians).
//
//   R_camera_brick = Rx(alpha) * Rz(theta) * Ry(beta) * C
//
// C is the reference attitude: a brick lying flat in front of a level camera with its long
// axis (x) along the camera's x, its width (y) along the optical axis and its top (z) up
// (-y of the camera). So beta is the brick's yaw about the (level) camera's vertical axis,
// alpha is the camera's pitch as seen from the brick, and theta a roll that stays near zero
// for a brick on the ground. The middle angle, theta, is where this Euler sequence is
// singular (theta = +-pi/2), far from anything a brick on the ground does; beta = +-pi/2
// (the brick seen end-on), which the thesis tests, is regular.
//
// Symmetry: the brick turned by pi about its own z axis is the same brick, and in this
// parametrisation that is exactly beta -> beta + pi.
using Pose6 = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d reference_attitude();  // C above
Eigen::Isometry3d pose_to_transform(const Pose6& pose);
Pose6 transform_to_pose(const Eigen::Isometry3d& T_camera_brick);

// Wraps an angle to (-pi, pi].
double wrap_angle(double a);
// Wraps an angle to (-pi/2, pi/2]: the brick's yaw modulo its 180-degree symmetry.
double wrap_half_turn(double a);

// a - b with the angles wrapped (beta modulo pi: the brick turned by pi about z is the same
// brick): the filter's innovation, and a difference of nearby poses.
Pose6 pose_difference(const Pose6& a, const Pose6& b);

// The angle between two brick long axes, in [0, pi/2]: 0 when parallel either way round.
double long_axis_angle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

// A pose on the ground (world z up): at (x, y, z), turned by yaw (rad) about z.
Eigen::Isometry3d planar_transform(double x, double y, double z, double yaw);
// The heading of T's x axis on the ground (about z, rad): planar_transform's yaw.
double planar_yaw(const Eigen::Isometry3d& T);

}  // namespace brickfit
