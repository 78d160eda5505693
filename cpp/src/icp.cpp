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
  // The fused loop's buffers (kept: no allocation once they have grown).
  std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> moved;
  std::vector<float> src, tgt, squared;
};

namespace {
// PCL's IterativeClosestPoint::computeTransformation with its DefaultConvergenceCriteria, for
// PointXYZ with the face grids' correspondences, step for step (the same float arithmetic, the
// same Umeyama SVD on the same matrices, the same thresholds: PCL sets the rotation threshold
// to 1 - transformation_epsilon, the relative MSE threshold to euclidean_fitness_epsilon, and
// keeps an absolute MSE threshold of 1e-12), without PCL's per-iteration copies of the cloud,
// correspondence lists and matrices. tests/test_icp.cpp checks it gives PCL's poses.
struct FusedOutcome {
  Eigen::Matrix4f T_brick_camera;
  int iterations = 0;
  bool converged = false;  // on its criteria (transform or MSE), not at the cap
  double sum_squared = 0.0;
  int correspondences = 0;
};

FusedOutcome fused_icp(const Cloud& scene, const ModelInfo& grids, const Cloud& model, const IcpConfig& config,
                       const Eigen::Matrix4f& guess, IcpRegistration::Impl& work);
}  // namespace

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
  if (grids && config.fused) {
    const Eigen::Matrix4f guess = T_camera_brick_guess.inverse().matrix().cast<float>();
    const FusedOutcome out = fused_icp(*scene_camera, impl_->grid_estimation->grids, *model_brick, config, guess, *impl_);
    result.T_camera_brick = Eigen::Isometry3d(Eigen::Matrix4d(out.T_brick_camera.cast<double>())).inverse();
    const Eigen::Quaterniond q(result.T_camera_brick.linear());
    result.T_camera_brick.linear() = q.normalized().toRotationMatrix();
    result.converged = out.converged;
    result.iterations = out.iterations;
    result.rms = out.correspondences == 0 ? std::numeric_limits<double>::infinity()
                                          : std::sqrt(out.sum_squared / out.correspondences);
    result.inlier_ratio = static_cast<double>(out.correspondences) / static_cast<double>(scene_camera->size());
    return result;
  }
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

namespace {
FusedOutcome fused_icp(const Cloud& scene, const ModelInfo& grids, const Cloud& model, const IcpConfig& config,
                       const Eigen::Matrix4f& guess, IcpRegistration::Impl& work) {
  FusedOutcome out;
  const size_t n = scene.size();
  auto& moved = work.moved;
  moved.resize(n);
  // The guess applied to the points (PCL's transformCloud: skipped when it is the identity).
  const bool identity = guess == Eigen::Matrix4f::Identity();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector4f p(scene[i].x, scene[i].y, scene[i].z, 1.0f);
    moved[i] = identity ? p : Eigen::Vector4f(guess * p);
  }
  Eigen::Matrix4f final_T = guess;
  const float max_sqr = static_cast<float>(config.max_correspondence_distance * config.max_correspondence_distance);
  const double rotation_threshold = 1.0 - config.transformation_epsilon;
  const double translation_threshold = config.transformation_epsilon;
  const double relative_mse = config.euclidean_fitness_epsilon;
  constexpr double kAbsoluteMse = 1e-12;  // DefaultConvergenceCriteria's default
  double previous_mse = std::numeric_limits<double>::max();
  work.src.resize(3 * n);
  work.tgt.resize(3 * n);
  for (;;) {
    // Correspondences at the current pose, in the points' order (FaceGridEstimation's).
    int m = 0;
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f q = moved[i].head<3>();
      float d2 = 0.0f;
      const int match = nearest_model_point(grids, q, d2);
      if (match < 0 || d2 > max_sqr) continue;
      work.src[3 * m] = q.x();
      work.src[3 * m + 1] = q.y();
      work.src[3 * m + 2] = q.z();
      const pcl::PointXYZ& t = model[static_cast<size_t>(match)];
      work.tgt[3 * m] = t.x;
      work.tgt[3 * m + 1] = t.y;
      work.tgt[3 * m + 2] = t.z;
      sum += d2;  // PCL's MSE: the mean of the correspondences' squared distances
      ++m;
    }
    out.sum_squared = sum;
    out.correspondences = m;
    if (m < 3) {  // PCL: not enough correspondences; not converged
      out.converged = false;
      break;
    }
    const Eigen::Map<const Eigen::Matrix<float, 3, Eigen::Dynamic>> src(work.src.data(), 3, m), tgt(work.tgt.data(), 3, m);
    Eigen::Matrix4f delta;
    {
      const instrument::ThirdParty eigen(instrument::Library::eigen);  // its temporaries
      delta = Eigen::umeyama(src, tgt, false);
    }
    for (size_t i = 0; i < n; ++i) moved[i] = delta * moved[i];
    final_T = delta * final_T;
    ++out.iterations;
    // DefaultConvergenceCriteria::hasConverged, in its order.
    if (out.iterations >= config.max_iterations) break;  // at the cap: PCL calls it converged, here it is not
    const double cos_angle = 0.5 * (delta.coeff(0, 0) + delta.coeff(1, 1) + delta.coeff(2, 2) - 1);
    const double translation_sqr = delta.coeff(0, 3) * delta.coeff(0, 3) + delta.coeff(1, 3) * delta.coeff(1, 3) +
                                   delta.coeff(2, 3) * delta.coeff(2, 3);
    if (cos_angle >= rotation_threshold && translation_sqr <= translation_threshold) {
      out.converged = true;
      break;
    }
    const double mse = sum / static_cast<double>(m);
    if (std::abs(mse - previous_mse) < kAbsoluteMse || std::abs(mse - previous_mse) / previous_mse < relative_mse) {
      out.converged = true;
      break;
    }
    previous_mse = mse;
  }
  out.T_brick_camera = final_T;
  return out;
}
}  // namespace

}  // namespace brickfit
