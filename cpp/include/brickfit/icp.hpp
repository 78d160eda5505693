// Registration of the brick model to the segmented points: PCL's point-to-point ICP.
#pragma once

#include <Eigen/Geometry>
#include <memory>

#include "brickfit/segmentation.hpp"

namespace brickfit {

struct IcpConfig {
  int max_iterations = 50;
  double max_correspondence_distance = 0.05;  // metres
  double transformation_epsilon = 1e-8;       // squared change of the transform, PCL's meaning
  double euclidean_fitness_epsilon = 1e-8;    // change of the mean squared error, m^2
  void validate() const;                      // throws std::invalid_argument naming the field
};

struct IcpResult {
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  double rms = 0.0;          // metres, eq. (12)
  int iterations = 0;
  bool converged = false;    // PCL's verdict (also true when max_iterations is reached)
  double inlier_ratio = 0.0; // share of segmented points with a model point within reach
};

// Registers the segmented points to the model. The segmented points are the source and the
// model the target: every visible surface point has its counterpart in the model, while
// model points on a face that happens to be hidden find no partner and do no harm. The
// result is returned as T_camera_brick, the inverse of the source-to-target transform.
//
// The RMS is eq. (12) over the final correspondences: the distance from each segmented point
// to its closest model point, within max_correspondence_distance.
class IcpRegistration {
 public:
  IcpRegistration();
  ~IcpRegistration();
  IcpRegistration(const IcpRegistration&) = delete;
  IcpRegistration& operator=(const IcpRegistration&) = delete;

  // Sets the model (brick frame) and builds its kd-tree once; align() reuses both until the
  // next set_model(). (PCL alone would rebuild the target's tree on every align call.)
  void set_model(const Cloud::ConstPtr& model_brick);
  // scene_camera: segmented points (camera frame), registered to the last model set.
  IcpResult align(const Cloud::ConstPtr& scene_camera, const Eigen::Isometry3d& T_camera_brick_guess,
                  const IcpConfig& config);
  // set_model(model_brick) then align().
  IcpResult align(const Cloud::ConstPtr& scene_camera, const Cloud::ConstPtr& model_brick,
                  const Eigen::Isometry3d& T_camera_brick_guess, const IcpConfig& config);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace brickfit
