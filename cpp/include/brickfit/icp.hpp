// Registration of the brick model to the segmented points: PCL's point-to-point ICP.
#pragma once

#include <Eigen/Geometry>
#include <memory>

#include "brickfit/cloud.hpp"
#include "brickfit/model.hpp"

namespace brickfit {

struct IcpConfig {
  int max_iterations = 50;
  double max_correspondence_distance = 0.05;  // metres
  double transformation_epsilon = 1e-8;       // squared change of the transform, PCL's meaning
  double euclidean_fitness_epsilon = 1e-8;    // change of the mean squared error, m^2
  // Closest points from the model's face grids in constant time (same correspondences as
  // a kd-tree; ICP 11-12x faster, BM_Icp in bench/results/REPORT.md) when the model comes with
  // them; else PCL's kd-tree.
  bool use_face_grids = true;
  // With the face grids: brickfit's own loop of PCL's point-to-point ICP (the same steps, float
  // arithmetic, SVD and convergence criteria, so the same poses; without PCL's per-iteration
  // copies and allocations). false: PCL's IterativeClosestPoint itself.
  bool fused = true;
  void validate() const;                      // throws std::invalid_argument naming the field
};

struct IcpResult {
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  double rms = 0.0;          // metres, eq. (12)
  int iterations = 0;
  bool converged = false;    // stopped on its criteria, before max_iterations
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
  struct Impl;
  // The configuration is validated here, once (std::invalid_argument naming the field).
  explicit IcpRegistration(const IcpConfig& config = {});
  ~IcpRegistration();
  IcpRegistration(const IcpRegistration&) = delete;
  IcpRegistration& operator=(const IcpRegistration&) = delete;

  // Sets the model (brick frame) for the align() calls that follow. With its face grids
  // (generate_model's ModelInfo) and config.use_face_grids, correspondences come from the
  // grids; otherwise a kd-tree is built here, once (PCL alone would rebuild it every call).
  void set_model(const Cloud::ConstPtr& model_brick, const ModelInfo* grids = nullptr);
  // scene_camera: segmented points (camera frame), registered to the last model set.
  IcpResult align(const Cloud::ConstPtr& scene_camera, const Eigen::Isometry3d& T_camera_brick_guess);
  // set_model(model_brick) (a kd-tree) then align().
  IcpResult align(const Cloud::ConstPtr& scene_camera, const Cloud::ConstPtr& model_brick,
                  const Eigen::Isometry3d& T_camera_brick_guess);
  const IcpConfig& config() const;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace brickfit
