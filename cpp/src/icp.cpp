#include "brickfit/icp.hpp"

#include "brickfit/checks.hpp"
#include "brickfit/instrument.hpp"

#include <pcl/console/print.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <mutex>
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
using Estimation = pcl::registration::CorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ, float>;

// PCL's correspondence estimation with the nearest neighbour taken from the model's face
// grids (nearest_model_point) instead of a kd-tree: exact, and constant time per point.
class FaceGridEstimation : public Estimation {
 public:
  ModelInfo grids;

  void determineCorrespondences(pcl::Correspondences& correspondences,
                                double max_distance = std::numeric_limits<double>::max()) override {
    if (!initCompute()) return;
    const float max_sqr = static_cast<float>(max_distance * max_distance);
    correspondences.resize(indices_->size());
    std::size_t n = 0;
    for (const auto idx : *indices_) {
      float d2 = 0.0f;
      const int match = nearest_model_point(grids, (*input_)[idx].getVector3fMap(), d2);
      if (match < 0 || d2 > max_sqr) continue;
      correspondences[n++] = pcl::Correspondence(idx, match, d2);
    }
    correspondences.resize(n);
    deinitCompute();
  }

  pcl::registration::CorrespondenceEstimationBase<pcl::PointXYZ, pcl::PointXYZ, float>::Ptr clone()
      const override {
    return std::make_shared<FaceGridEstimation>(*this);
  }
};

// PCL keeps the iteration count and the final correspondences protected; expose them.
class InspectableIcp : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ, float> {
 public:
  int iterations() const { return nr_iterations_; }
  const pcl::Correspondences& correspondences() const { return *correspondences_; }
};
// PCL reports a fit without enough correspondences on stderr; here that is an invalid
// estimate, said in the result. Its console is quietened only while brickfit aligns, and put
// back as it was after: the process's other PCL users keep their verbosity.
class QuietPcl {
 public:
  QuietPcl() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (depth_++ == 0) {
      saved_ = pcl::console::getVerbosityLevel();
      pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    }
  }
  ~QuietPcl() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--depth_ == 0) pcl::console::setVerbosityLevel(saved_);
  }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int depth_ = 0;
  static inline pcl::console::VERBOSITY_LEVEL saved_ = pcl::console::L_INFO;
};

}  // namespace

struct IcpRegistration::Impl {
  IcpConfig config;
  InspectableIcp icp;
  Cloud aligned;
  Cloud::ConstPtr model;
  bool has_grids = false;
  bool tree_built = false;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
  std::shared_ptr<FaceGridEstimation> grid_estimation{new FaceGridEstimation};
  Estimation::Ptr tree_estimation{new Estimation};
};

IcpRegistration::IcpRegistration(const IcpConfig& config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = config;
}

const IcpConfig& IcpRegistration::config() const { return impl_->config; }
IcpRegistration::~IcpRegistration() = default;

void IcpRegistration::set_model(const Cloud::ConstPtr& model_brick, const ModelInfo* grids) {
  impl_->model = model_brick;
  impl_->has_grids = grids != nullptr && grids->grid_count > 0;
  if (impl_->has_grids) impl_->grid_estimation->grids = *grids;
  impl_->tree_built = false;  // built on the first align() that needs it
}

IcpResult IcpRegistration::align(const Cloud::ConstPtr& scene_camera,
                                 const Cloud::ConstPtr& model_brick,
                                 const Eigen::Isometry3d& T_camera_brick_guess) {
  set_model(model_brick);
  return align(scene_camera, T_camera_brick_guess);
}

IcpResult IcpRegistration::align(const Cloud::ConstPtr& scene_camera,
                                 const Eigen::Isometry3d& T_camera_brick_guess) {
  const Cloud::ConstPtr& model_brick = impl_->model;
  const IcpConfig& config = impl_->config;
  IcpResult result;
  result.T_camera_brick = T_camera_brick_guess;
  if (!scene_camera || !model_brick || scene_camera->size() < 3 || model_brick->size() < 3) {
    return result;
  }
  // Non-finite or absurd input cannot be registered (and PCL's kd-tree aborts on it): not
  // converged, the guess returned. The binding rejects such input with a named error first.
  if (!transform_in_range(T_camera_brick_guess) || !points_in_range(*scene_camera) ||
      !points_in_range(*model_brick)) {
    return result;
  }
  auto& icp = impl_->icp;
  // PCL's calls, setters included (setInputSource/Target rebuild its field lists): PCL's allocations.
  const instrument::ThirdParty pcl(instrument::Library::pcl);
  icp.setMaximumIterations(config.max_iterations);
  icp.setMaxCorrespondenceDistance(config.max_correspondence_distance);
  icp.setTransformationEpsilon(config.transformation_epsilon);
  icp.setEuclideanFitnessEpsilon(config.euclidean_fitness_epsilon);
  const bool grids = impl_->has_grids && config.use_face_grids;
  if (!grids && !impl_->tree_built) {
    impl_->tree->setInputCloud(model_brick);
    impl_->tree_built = true;
  }
  if (grids) {
    icp.setCorrespondenceEstimation(impl_->grid_estimation);
  } else {
    icp.setCorrespondenceEstimation(impl_->tree_estimation);
  }
  icp.setInputSource(scene_camera);
  icp.setInputTarget(model_brick);
  // The tree built above (or none, with grids): PCL must not rebuild it on every call.
  icp.setSearchMethodTarget(impl_->tree, true);

  const Eigen::Matrix4f guess_brick_camera = T_camera_brick_guess.inverse().matrix().cast<float>();
  {
    const QuietPcl quiet;
    icp.align(impl_->aligned, guess_brick_camera);
  }

  const Eigen::Matrix4d T_brick_camera = icp.getFinalTransformation().cast<double>();
  result.T_camera_brick = Eigen::Isometry3d(T_brick_camera).inverse();
  // Re-orthonormalise: the float SVD solution drifts from a rotation by ~1e-7.
  const Eigen::Quaterniond q(result.T_camera_brick.linear());
  result.T_camera_brick.linear() = q.normalized().toRotationMatrix();
  // PCL calls a run that hit max_iterations converged; here only a run that stopped on its
  // own criteria (transform or fitness change) is.
  using Criteria = pcl::registration::DefaultConvergenceCriteria<float>;
  const auto state = icp.getConvergeCriteria()->getConvergenceState();
  result.converged = icp.hasConverged() && state != Criteria::CONVERGENCE_CRITERIA_ITERATIONS &&
                     state != Criteria::CONVERGENCE_CRITERIA_FAILURE_AFTER_MAX_ITERATIONS &&
                     state != Criteria::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES;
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
