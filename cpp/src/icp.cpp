#include "brickfit/icp.hpp"

#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <stdexcept>

namespace brickfit {

void IcpConfig::validate() const {
  if (max_iterations < 1) {
    throw std::invalid_argument("IcpConfig.max_iterations: expected >= 1, got " +
                                std::to_string(max_iterations));
  }
  if (!(max_correspondence_distance > 0.0) || !std::isfinite(max_correspondence_distance)) {
    throw std::invalid_argument("IcpConfig.max_correspondence_distance: expected a positive number of metres");
  }
  if (!(transformation_epsilon >= 0.0) || !(euclidean_fitness_epsilon >= 0.0)) {
    throw std::invalid_argument("IcpConfig epsilons: expected non-negative numbers");
  }
}

namespace {
// PCL keeps the iteration count and the final correspondences protected; expose them.
class InspectableIcp : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ, float> {
 public:
  int iterations() const { return nr_iterations_; }
  const pcl::Correspondences& correspondences() const { return *correspondences_; }
};
}  // namespace

struct IcpRegistration::Impl {
  InspectableIcp icp;
  Cloud aligned;
  Cloud::ConstPtr model;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
};

IcpRegistration::IcpRegistration() : impl_(std::make_unique<Impl>()) {}
IcpRegistration::~IcpRegistration() = default;

void IcpRegistration::set_model(const Cloud::ConstPtr& model_brick) {
  impl_->model = model_brick;
  if (model_brick && !model_brick->empty()) impl_->tree->setInputCloud(model_brick);
}

IcpResult IcpRegistration::align(const Cloud::ConstPtr& scene_camera,
                                 const Cloud::ConstPtr& model_brick,
                                 const Eigen::Isometry3d& T_camera_brick_guess,
                                 const IcpConfig& config) {
  set_model(model_brick);
  return align(scene_camera, T_camera_brick_guess, config);
}

IcpResult IcpRegistration::align(const Cloud::ConstPtr& scene_camera,
                                 const Eigen::Isometry3d& T_camera_brick_guess,
                                 const IcpConfig& config) {
  const Cloud::ConstPtr& model_brick = impl_->model;
  config.validate();
  IcpResult result;
  result.T_camera_brick = T_camera_brick_guess;
  if (!scene_camera || !model_brick || scene_camera->size() < 3 || model_brick->size() < 3) {
    return result;
  }
  auto& icp = impl_->icp;
  icp.setMaximumIterations(config.max_iterations);
  icp.setMaxCorrespondenceDistance(config.max_correspondence_distance);
  icp.setTransformationEpsilon(config.transformation_epsilon);
  icp.setEuclideanFitnessEpsilon(config.euclidean_fitness_epsilon);
  icp.setInputSource(scene_camera);
  icp.setInputTarget(model_brick);
  icp.setSearchMethodTarget(impl_->tree, true);  // the tree set_model() built: no rebuild

  const Eigen::Matrix4f guess_brick_camera = T_camera_brick_guess.inverse().matrix().cast<float>();
  icp.align(impl_->aligned, guess_brick_camera);

  const Eigen::Matrix4d T_brick_camera = icp.getFinalTransformation().cast<double>();
  result.T_camera_brick = Eigen::Isometry3d(T_brick_camera).inverse();
  // Re-orthonormalise: the float SVD solution drifts from a rotation by ~1e-7.
  const Eigen::Quaterniond q(result.T_camera_brick.linear());
  result.T_camera_brick.linear() = q.normalized().toRotationMatrix();
  result.converged = icp.hasConverged();
  result.iterations = icp.iterations();

  const auto& corr = icp.correspondences();
  double sum = 0.0;
  for (const auto& c : corr) sum += c.distance;  // squared distances
  result.rms = corr.empty() ? std::numeric_limits<double>::infinity()
                            : std::sqrt(sum / static_cast<double>(corr.size()));
  result.inlier_ratio = static_cast<double>(corr.size()) / static_cast<double>(scene_camera->size());
  return result;
}

}  // namespace brickfit
