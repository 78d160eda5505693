// The initialisation module (thesis sec. 3.4, eq. 7-11): a rough pose from the segmented
// points alone, for the first frame and after an outlier.
#pragma once

#include <Eigen/Geometry>

#include "brickfit/brick.hpp"
#include "brickfit/cloud.hpp"
#include "brickfit/model.hpp"

namespace brickfit {

// The thesis's fixed camera attitude (eq. 11 fixes the other angles for its camera): a camera
// pitched down by pi/4 with no roll. The world frame here has z up and x along the camera's
// horizontal viewing direction; only the rotation matters.
constexpr double kDefaultCameraPitch = M_PI / 4;
Eigen::Isometry3d default_T_world_camera(double pitch = kDefaultCameraPitch);

// eq. (8)-(10): the brick's yaw about the world's vertical, from the principal direction of
// the points projected onto the ground plane, in (-pi/2, pi/2] (the brick's symmetry).
// R_world_camera: the camera's attitude in a world frame whose z axis points up.
double initial_yaw(const Cloud& points_camera, const Eigen::Matrix3d& R_world_camera);

// eq. (7) and (11): the brick lying flat (its z along the world's up) with the given yaw, and
// its centre at the mean of the points (eq. 7), moved back by the offset between the brick's
// centre and the centroid of its visible faces (the model's own centroid): the mean of
// surface points lies on the camera's side of the centre, by up to half the brick's width.
// Then, along the brick's length and width, the centre is put at the middle of the points'
// extent (1st to 99th percentile), which perspective does not bias as it biases the mean.
// model: the configuration of the model whose centroid is used (the tracker's own).
Eigen::Isometry3d initial_pose(const Cloud& points_camera, const Eigen::Matrix3d& R_world_camera,
                               double yaw, const Brick& brick, const ModelConfig& model = {});

}  // namespace brickfit
