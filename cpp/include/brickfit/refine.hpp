// Refinement of a registered brick pose against the exact box surface and the colour
// silhouette, with the pose's covariance (beyond the thesis: docs/weak_axis.md).
//
// Point-to-point ICP against a sampled model (the thesis's eq. 1-2 and its ICP) leaves the
// brick free to slide along a direction the depth hardly constrains: its length when seen
// broadside (the end faces are grazing or eroded away), its width when seen end-on. This
// step minimises, by Gauss-Newton over the pose,
//   - point-to-box residuals: each segmented point to the closest point of the brick's
//     faces that face the camera (point-to-plane inside a face, point-to-point beyond its
//     edges), weighted by the depth noise at its range;
//   - silhouette residuals: each pixel of the colour component's outline to the outline of
//     the brick projected at the pose (the convex hull of its projected corners), in pixels,
//     weighted by pixel_sigma; the outline is sharp to a pixel exactly where depth is weak;
// both with a Huber loss. The inverse of the normal equations at the solution is the pose's
// covariance; the depth terms' alone say which directions depth left weak (degeneracy-aware
// ICP, Zhang, Kaess and Singh, ICRA 2016).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/cloud.hpp"

namespace brickfit {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct RefineConfig {
  // false: the thesis's registration alone (ICP against the sampled model), no covariance.
  bool enabled = true;
  int max_iterations = 20;        // 3-5 from a tracked pose; more from a poor initialisation
  double step_tolerance = 1e-4;  // metres and radians: converged when a step is below both...
  double cost_tolerance = 1e-4;  // ...or lowers the cost by less than this share of it
  // Depth noise (one sigma, metres) at range z: depth_sigma_a + depth_sigma_b (z - 0.4 m)^2,
  // the Kinect-like model of docs/bricks_and_sensor.md.
  double depth_sigma_a = 0.0012;
  double depth_sigma_b = 0.0019;
  double pixel_sigma = 1.0;       // pixels, one sigma of an outline pixel
  int max_edge_points = 150;      // the outline is sub-sampled evenly to this many pixels
  double huber = 2.0;             // sigmas: residuals beyond this count linearly
  // metres: points further from the box pull no more (their cost stays that of this distance)
  double max_distance = 0.15;
  // metres: the points this close to the box at the solution are its inliers (inlier_rms and
  // inlier_ratio, the tracker's RMS and inlier checks); ICP's correspondence distance.
  double inlier_distance = 0.05;
  bool use_silhouette = true;     // false: the point-to-box term alone
  void validate() const;          // throws std::invalid_argument naming the field
};

struct RefineResult {
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  // Covariance of the pose in the brick frame, [x y z rx ry rz] (metres, radians) of a
  // perturbation T_camera_brick * Exp(delta): the inverse of the normal equations, scaled up
  // by the residuals' chi-square per degree of freedom when that exceeds 1.
  Matrix6d covariance = Matrix6d::Zero();
  // Standard deviations (same order and frame) that the depth terms alone would give:
  // large along the directions the depth does not constrain.
  Vector6d depth_only_sigma = Vector6d::Zero();
  int iterations = 0;
  // The last step was below step_tolerance, or lowered the cost by less than cost_tolerance,
  // or no fraction of a short (< 50 step tolerances) Gauss-Newton step lowered it.
  bool converged = false;
  double depth_rms = 0.0;   // metres, points to the box, over the points within max_distance
  double inlier_rms = 0.0;  // metres, the same over the points within inlier_distance (eq. 12's direction: points to model)
  double inlier_ratio = 0.0;  // share of all points within inlier_distance
  double edge_rms = 0.0;    // pixels, outline to outline
  int depth_points = 0;
  int edge_points = 0;
  bool ok = false;          // a finite solution was found (else T_camera_brick is the guess)
};

// T * Exp(delta): T perturbed in its own (brick) frame by delta = [translation; rotation
// vector], the convention of RefineResult::covariance.
Eigen::Isometry3d perturb_in_brick_frame(const Eigen::Isometry3d& T, const Vector6d& delta);

// scene_camera: the segmented points (camera frame); outline_px: the colour component's
// outline pixels (pixel centres, full-image coordinates) that are brick edges (not the image
// border or a search region's border); may be empty. guess: the registered pose.
RefineResult refine_pose(const Cloud& scene_camera, const std::vector<Eigen::Vector2f>& outline_px,
                         const Brick& brick, const CameraIntrinsics& camera,
                         const Eigen::Isometry3d& T_camera_brick_guess, const RefineConfig& config);

}  // namespace brickfit
