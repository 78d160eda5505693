#include "brickfit/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <opencv2/imgproc.hpp>
#include <pcl/kdtree/kdtree_flann.h>

#include "brickfit/initialization.hpp"
#include "brickfit/instrument.hpp"

namespace brickfit {

namespace {
using Clock = std::chrono::steady_clock;

// Adds the seconds from its construction to its destruction to `out`.
class StageTimer {
 public:
  explicit StageTimer(double& out) : out_(out), t0_(Clock::now()) {}
  ~StageTimer() { out_ += std::chrono::duration<double>(Clock::now() - t0_).count(); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& out_;
  Clock::time_point t0_;
};

// A brick whose section is square (width == height, as all of MBZIRC's) is the same box after
// a quarter turn about its long axis: a fit can come back turned so (seen from afar, ICP may
// roll it from the initialisation's upright guess onto a side). Of the four equivalent poses,
// the fit takes the one whose z is nearest the world's up, as the initialisation's (eq. 8-11:
// the brick lies flat), so the plate's face is +z as docs/frames.md says. The covariance (brick
// frame) turns with it. A brick of another section is left as it is.
void make_upright(Eigen::Isometry3d& T_camera_brick, RefineResult* refine, const Eigen::Matrix3d& R_world_camera,
                  const Brick& brick) {
  if (std::abs(brick.width - brick.height) > 1e-9 * std::max(brick.width, brick.height)) return;
  const Eigen::Vector3d up = (R_world_camera * T_camera_brick.linear()).transpose() * Eigen::Vector3d::UnitZ();
  // The quarter turns about x, k = 0..3, put the brick's z along (0, -sin, cos)(k pi / 2).
  const double score[4] = {up.z(), -up.y(), -up.z(), up.y()};
  const int k = static_cast<int>(std::max_element(score, score + 4) - score);
  if (k == 0) return;
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(k * M_PI_2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_camera_brick.linear() = T_camera_brick.linear() * Rx;
  if (refine == nullptr) return;
  refine->T_camera_brick = T_camera_brick;
  // T Exp(d) Rx = (T Rx) Exp(Rx^T d): the perturbation in the new frame is Rx^T d (both halves).
  Eigen::Matrix<double, 6, 6> B = Eigen::Matrix<double, 6, 6>::Zero();
  B.topLeftCorner<3, 3>() = Rx.transpose();
  B.bottomRightCorner<3, 3>() = Rx.transpose();
  refine->covariance = B * refine->covariance * B.transpose();
  refine->depth_only_sigma = B.cwiseAbs() * refine->depth_only_sigma;  // a signed permutation
}
}  // namespace

const char* const kModeNames[3] = {"single", "init", "kf"};

Eigen::Isometry3d filter_frame_T_world() {
  Eigen::Matrix3d R_world_filter;
  R_world_filter.col(0) = -Eigen::Vector3d::UnitY();
  R_world_filter.col(1) = -Eigen::Vector3d::UnitZ();
  R_world_filter.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_filter.transpose();
  return T;
}

TrackerMode parse_mode(const std::string& name) {
  for (int i = 0; i < 3; ++i) {
    if (name == kModeNames[i]) return static_cast<TrackerMode>(i);
  }
  throw std::invalid_argument("mode: expected 'single', 'init' or 'kf', got '" + name + "'");
}

std::string mode_name(TrackerMode mode) {
  const int i = static_cast<int>(mode);
  return i >= 0 && i < 3 ? kModeNames[i] : "?";
}

std::string status_name(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::no_brick: return "no_brick";
    case Status::truncated: return "truncated";
    case Status::too_few_points: return "too_few_points";
    case Status::fit_rejected: return "fit_rejected";
    case Status::not_converged: return "not_converged";
  }
  return "?";
}

void TrackerConfig::validate() const {
  model.validate();
  icp.validate();
  refine.validate();
  kalman.validate();
  if (segmentation_budget < 0 || segmentation_budget > 10000000) {
    throw std::invalid_argument("TrackerConfig.segmentation_budget: expected 0 (every pixel) to 10000000 samples, got " +
                                std::to_string(segmentation_budget));
  }
  if (min_pixels < 1) throw std::invalid_argument("TrackerConfig.min_pixels: expected >= 1");
  if (value_floor < 0 || value_floor > 255) {
    throw std::invalid_argument("TrackerConfig.value_floor: expected 0 to 255, got " + std::to_string(value_floor));
  }
  if (mask_erosion < 0 || mask_erosion > kMaxErosion) {
    throw std::invalid_argument("TrackerConfig.mask_erosion: expected 0 to " + std::to_string(kMaxErosion) +
                                " pixels, got " + std::to_string(mask_erosion));
  }
  if (min_points < 3) throw std::invalid_argument("TrackerConfig.min_points: expected >= 3");
  if (max_points < 0 || max_points > 10000000) {
    throw std::invalid_argument("TrackerConfig.max_points: expected 0 (all) to 10000000, got " +
                                std::to_string(max_points));
  }
  if (!(min_depth >= 0.0f) || !(max_depth > min_depth) || !(max_depth <= kMaxCoordinate)) {
    throw std::invalid_argument("TrackerConfig.min_depth/max_depth: expected 0 <= min_depth < max_depth <= " +
                                std::to_string(static_cast<int>(kMaxCoordinate)) + " m");
  }
  if (!(max_rms > 0.0)) throw std::invalid_argument("TrackerConfig.max_rms: expected > 0 m");
  if (!(max_silhouette_offset >= 0.0)) {
    throw std::invalid_argument("TrackerConfig.max_silhouette_offset: expected a share >= 0");
  }
  if (!(min_silhouette_iou >= 0.0 && min_silhouette_iou <= 1.0)) {
    throw std::invalid_argument("TrackerConfig.min_silhouette_iou: expected a value in [0, 1]");
  }
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0)) {
    throw std::invalid_argument("TrackerConfig.min_inlier_ratio: expected a value in [0, 1]");
  }
  if (!(roi_margin >= 0.0 && roi_margin <= 100.0) || roi_margin_pixels < 0 || roi_margin_pixels > 100000) {
    throw std::invalid_argument("TrackerConfig.roi_margin, roi_margin_pixels: expected margins in [0, 100] "
                                "(a share of the box) and [0, 100000] pixels");
  }
  if (!(model_reuse_angle >= 0.0 && model_reuse_angle <= M_PI)) {
    throw std::invalid_argument("TrackerConfig.model_reuse_angle: expected [0, pi] rad");
  }
  if (!(frame_interval > 0.0 && frame_interval <= 3600.0)) {
    throw std::invalid_argument("TrackerConfig.frame_interval: expected (0, 3600] s");
  }
  if (min_silhouette_offset_pixels < 0) {
    throw std::invalid_argument("TrackerConfig.min_silhouette_offset_pixels: expected >= 0 pixels");
  }
  if (!(min_corner_depth >= 0.0)) throw std::invalid_argument("TrackerConfig.min_corner_depth: expected >= 0 m");
  if (single_guess) validate_transform(*single_guess, "TrackerConfig.single_guess");
  for (double v : measurement_noise_floor) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument("TrackerConfig.measurement_noise_floor: expected six variances >= 0");
    }
  }
}

Tracker::Tracker(const CameraIntrinsics& camera, const Brick& brick, const TrackerConfig& config)
    : camera_(camera),
      brick_(brick),
      config_(config),
      icp_(config.icp),
      filter_(config.kalman),
      scene_(new Cloud),
      model_(new Cloud) {
  camera_.validate();
  brick_.validate();
  config_.validate();
  const size_t pixels = static_cast<size_t>(camera_.width) * static_cast<size_t>(camera_.height);
  scene_->reserve(std::min(pixels, config_.max_points > 0 ? 2 * static_cast<size_t>(config_.max_points) : size_t{4096}));
  model_->reserve(static_cast<size_t>(config_.model.max_points + 64));
  colour_ = brick_.hsv;
  if (!config_.thesis_thresholds) colour_.val_min = std::min(colour_.val_min, config_.value_floor);
  segmenter_.set_colour_table(config_.colour_table);
  segmenter_.set_budget(config_.segmentation_budget);
  if (config_.colour_table) ColourTable::of(colour_);  // built now, not on the first frame
}

double Tracker::thesis_rms(const cv::Mat& depth) const {
  if (!last_fit_) return std::numeric_limits<double>::quiet_NaN();
  auto dense = std::make_shared<Cloud>();
  segmenter_.back_project(depth, camera_, 0, config_.min_depth, config_.max_depth, *dense);
  Cloud model;
  generate_model(brick_, *last_fit_, config_.model, model);
  if (dense->empty() || model.empty()) return std::numeric_limits<double>::quiet_NaN();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(dense);
  std::vector<int> index(1);
  std::vector<float> squared(1);
  double sum = 0.0;
  for (const auto& m : model) {
    const Eigen::Vector3f p = (last_fit_->cast<float>() * m.getVector3fMap());
    tree.nearestKSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), 1, index, squared);
    sum += squared[0];
  }
  return std::sqrt(sum / static_cast<double>(model.size()));
}

void Tracker::reset() {
  filter_.forget();
  last_fit_.reset();
  filter_in_world_ = false;
  last_stamp_ = std::numeric_limits<double>::quiet_NaN();
  model_cached_ = false;
}

void Tracker::prepare_model(const Eigen::Isometry3d& T_camera_brick, Estimate& est) {
  const StageTimer timer(est.times.model);
  const Eigen::Vector3d v = camera_in_brick(T_camera_brick);
  const Eigen::Vector3i signs(v.x() >= 0 ? 1 : -1, v.y() >= 0 ? 1 : -1, v.z() >= 0 ? 1 : -1);
  const double angle = view_angle(v);
  if (model_cached_ && signs == model_signs_ &&
      std::abs(angle - model_view_angle_) <= config_.model_reuse_angle) {
    est.view_angle = model_view_angle_;
    return;
  }
  const ModelInfo info = generate_model(brick_, T_camera_brick, config_.model, *model_);
  est.view_angle = info.view_angle;
  icp_.set_model(model_, &info);  // kept for the frames that reuse it
  model_cached_ = config_.model_reuse_angle > 0.0;
  model_signs_ = signs;
  model_view_angle_ = angle;
}

bool Tracker::project_corners(const Eigen::Isometry3d& T_camera_brick,
                              std::array<Eigen::Vector2d, 8>& uv) const {
  const Eigen::Vector3d half(0.5 * brick_.length, 0.5 * brick_.width, 0.5 * brick_.height);
  return project_box_corners(camera_, half, T_camera_brick, config_.min_corner_depth, uv);
}

Tracker::Silhouette Tracker::silhouette(const Eigen::Isometry3d& T_camera_brick) {
  std::array<Eigen::Vector2d, 8> uv;
  if (!project_corners(T_camera_brick, uv)) return {};
  std::array<cv::Point, 8> corners;
  for (size_t i = 0; i < uv.size(); ++i) {
    corners[i] = cv::Point(static_cast<int>(std::lround(uv[i].x())), static_cast<int>(std::lround(uv[i].y())));
  }
  {
    const instrument::ThirdParty opencv(instrument::Library::opencv);
    cv::convexHull(cv::Mat(8, 1, CV_32SC2, corners.data()), hull_);  // hull_ keeps its capacity
  }
  Silhouette s;
  s.iou = segmenter_.silhouette_iou(hull_);
  const cv::Rect fitted = cv::boundingRect(hull_);
  const cv::Rect& seen = segmenter_.last().bbox;
  s.offset = std::max({std::abs(fitted.x - seen.x), std::abs(fitted.y - seen.y),
                       std::abs(fitted.br().x - seen.br().x), std::abs(fitted.br().y - seen.br().y)});
  return s;
}

Tracker::Fit Tracker::register_points(const Eigen::Isometry3d& guess, Estimate& est) {
  Fit fit;
  {
    const StageTimer timer(est.times.icp);
    fit.icp = icp_.align(scene_, guess);
  }
  est.iterations += fit.icp.iterations;
  fit.T_camera_brick = fit.icp.T_camera_brick;
  fit.converged = fit.icp.converged;
  fit.rms = fit.icp.rms;
  fit.inlier_ratio = fit.icp.inlier_ratio;
  if (config_.refine.enabled) {
    const StageTimer timer(est.times.refine);
    fit.refine = refine_pose(*scene_, outline_, brick_, camera_, fit.icp.T_camera_brick, config_.refine);
    fit.refined = fit.refine.ok;
    if (fit.refined) {
      fit.T_camera_brick = fit.refine.T_camera_brick;
      fit.rms = fit.refine.inlier_rms;
      fit.inlier_ratio = fit.refine.inlier_ratio;
    }
    // The refinement starts where ICP stopped and has the last word: ICP at its iteration cap
    // (still sliding along the weak axis, which the refinement fixes) is fine if it converges.
    fit.converged = fit.refine.ok && fit.refine.converged;
  }
  return fit;
}

Eigen::Matrix<double, 6, 6> Tracker::measurement_noise(const Fit& fit) const {
  // J: the filter's pose variables against a perturbation in the brick frame (numerically).
  const Eigen::Isometry3d T = T_filter_camera_ * fit.T_camera_brick;
  const Pose6 z0 = transform_to_pose(T);
  constexpr double h = 1e-6;
  Eigen::Matrix<double, 6, 6> J;
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d[k] = h;
    J.col(k) = pose_difference(transform_to_pose(perturb_in_brick_frame(T, d)), z0) / h;
  }
  Eigen::Matrix<double, 6, 6> R = J * fit.refine.covariance * J.transpose();
  for (int i = 0; i < 6; ++i) R(i, i) += config_.measurement_noise_floor[i];
  return R;
}

Status Tracker::check_fit(const Fit& fit, Silhouette& silhouette_out) {
  silhouette_out = {};
  const Eigen::Isometry3d& T = fit.T_camera_brick;
  const double limit = config_.max_rms * std::max(1.0, T.translation().norm());
  if (!(std::isfinite(fit.rms) && fit.rms <= limit && fit.inlier_ratio >= config_.min_inlier_ratio &&
        T.matrix().allFinite() && T.translation().z() > 0.0)) {
    return Status::fit_rejected;
  }
  silhouette_out = silhouette(T);
  const cv::Rect& seen = segmenter_.last().bbox;
  const double max_offset = std::max<double>(config_.min_silhouette_offset_pixels,
                                             config_.max_silhouette_offset * std::max(seen.width, seen.height));
  if (!(silhouette_out.iou >= config_.min_silhouette_iou && silhouette_out.offset <= max_offset)) {
    return Status::fit_rejected;
  }
  return fit.converged ? Status::ok : Status::not_converged;
}

void Tracker::accept_fit(const Fit& fit, const Silhouette& silhouette, Estimate& est) {
  est.T_camera_brick_icp = fit.icp.T_camera_brick;
  est.T_camera_brick_fit = fit.T_camera_brick;
  est.T_camera_brick = fit.T_camera_brick;
  est.rms = fit.rms;  // at the pose returned
  est.inlier_ratio = fit.inlier_ratio;
  est.icp_converged = fit.icp.converged;
  est.silhouette_iou = silhouette.iou;
  est.silhouette_offset = silhouette.offset;
  est.refined = fit.refined;
  if (est.refined) {
    est.pose_covariance = fit.refine.covariance;
    est.depth_only_sigma = fit.refine.depth_only_sigma;
    est.outline_points = fit.refine.edge_points;
    est.edge_rms = fit.refine.edge_rms;
    est.refine_iterations = fit.refine.iterations;
  }
}

cv::Rect Tracker::predicted_roi(const Eigen::Isometry3d& T_camera_brick) const {
  std::array<Eigen::Vector2d, 8> uv;
  if (!project_corners(T_camera_brick, uv)) return {};  // behind or at the camera: search everything
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (const auto& c : uv) {
    u0 = std::min(u0, c.x());
    v0 = std::min(v0, c.y());
    u1 = std::max(u1, c.x());
    v1 = std::max(v1, c.y());
  }
  const double mu = config_.roi_margin * (u1 - u0) + config_.roi_margin_pixels;
  const double mv = config_.roi_margin * (v1 - v0) + config_.roi_margin_pixels;
  const double x0 = std::max(0.0, std::floor(u0 - mu));
  const double y0 = std::max(0.0, std::floor(v0 - mv));
  const double x1 = std::min<double>(camera_.width, std::ceil(u1 + mu));
  const double y1 = std::min<double>(camera_.height, std::ceil(v1 + mv));
  if (x1 <= x0 || y1 <= y0) return {};
  return cv::Rect(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0),
                  static_cast<int>(y1 - y0));
}

Status Tracker::initialise_and_fit(const Eigen::Matrix3d& R_world_camera, Estimate& est) {
  model_cached_ = false;  // the hypotheses overwrite the model
  const double yaw = initial_yaw(*scene_, R_world_camera);  // eq. (8)-(10)
  const int n_hyp = config_.yaw_hypotheses ? 2 : 1;
  Fit best;
  Silhouette best_silhouette;
  Status status = Status::fit_rejected;
  for (int h = 0; h < n_hyp; ++h) {
    Eigen::Isometry3d guess;
    ModelInfo info;
    {
      const StageTimer timer(est.times.model);
      guess = initial_pose(*scene_, R_world_camera, yaw + h * M_PI_2, brick_, config_.model);
      info = generate_model(brick_, guess, config_.model, *model_);
      icp_.set_model(model_, &info);
    }
    Fit fit = register_points(guess, est);
    make_upright(fit.T_camera_brick, fit.refined ? &fit.refine : nullptr, R_world_camera, brick_);
    Silhouette sil;
    const Status s = check_fit(fit, sil);
    if (s == Status::not_converged && status == Status::fit_rejected) status = s;
    if (s == Status::ok && (status != Status::ok || fit.icp.rms < best.icp.rms)) {
      best = fit;
      best_silhouette = sil;
      status = Status::ok;
      est.view_angle = info.view_angle;
    }
  }
  if (status == Status::ok) accept_fit(best, best_silhouette, est);
  return status;
}

double Tracker::check_inputs(const cv::Mat& rgb, const cv::Mat& depth, const Eigen::Isometry3d* T_world_camera,
                             double stamp) {
  validate_image(rgb, CV_8UC3, camera_.height, camera_.width, "rgb");
  validate_image(depth, CV_32FC1, camera_.height, camera_.width, "depth");
  if (T_world_camera) validate_transform(*T_world_camera, "T_world_camera");
  double dt = config_.frame_interval;
  if (std::isfinite(stamp)) {
    if (std::isfinite(last_stamp_)) {
      if (stamp < last_stamp_) {
        throw std::invalid_argument("stamp: expected time stamps that do not go back, got " +
                                    std::to_string(stamp) + " after " + std::to_string(last_stamp_));
      }
      dt = stamp - last_stamp_;
    }
    last_stamp_ = stamp;
  }
  return dt;
}

SegmentationResult Tracker::detect(const cv::Mat& rgb, Estimate& est) {
  const StageTimer timer(est.times.segmentation);
  SegmentationResult seg = segmenter_.segment(rgb, colour_, est.roi, config_.min_pixels, config_.mask_erosion);
  est.classified_pixels += seg.classified;
  est.used_roi = !est.roi.empty();
  // Lost from the predicted region, or cut by its border (the region was predicted too
  // small, and the brick's extent would be wrong): look everywhere.
  est.region_clipped = est.used_roi && seg.found && segmenter_.clipped_by_region();
  if (est.used_roi && (!seg.found || est.region_clipped)) {
    est.roi = cv::Rect();
    est.used_roi = false;
    seg = segmenter_.segment(rgb, colour_, est.roi, config_.min_pixels, config_.mask_erosion);
    est.classified_pixels += seg.classified;
  }
  if (est.roi.empty()) est.roi = cv::Rect(0, 0, camera_.width, camera_.height);
  est.pixel_count = seg.pixel_count;
  est.bbox = seg.bbox;
  if (seg.found && config_.refine.enabled && config_.refine.use_silhouette) segmenter_.outline(outline_);
  return seg;
}

Status Tracker::segment_and_project(const cv::Mat& rgb, const cv::Mat& depth, Estimate& est) {
  const SegmentationResult seg = detect(rgb, est);  // Fig. 2
  if (!seg.found) return Status::no_brick;
  est.truncated = seg.bbox.x <= 0 || seg.bbox.y <= 0 || seg.bbox.x + seg.bbox.width >= camera_.width ||
                  seg.bbox.y + seg.bbox.height >= camera_.height;
  if (est.truncated && config_.reject_truncated) return Status::truncated;
  {
    const StageTimer timer(est.times.back_projection);
    est.point_count = segmenter_.back_project(depth, camera_, config_.max_points, config_.min_depth,
                                              config_.max_depth, *scene_);
  }
  return est.point_count < config_.min_points ? Status::too_few_points : Status::ok;
}

void Tracker::lose_track() {
  filter_.forget();  // the next good frame re-initialises (the config was validated at construction)
  scene_->clear();
}

Estimate& Tracker::finish(Status status, Estimate& est) {
  est.status = status;
  if (est.valid) {
    last_fit_ = est.T_camera_brick_fit;
  } else {
    last_fit_.reset();
    lose_track();
  }
  est.state = filter_.state();
  est.covariance = filter_.covariance();
  return est;
}

Status Tracker::fit_single(const Eigen::Matrix3d& R_world_camera, Estimate& est) {
  model_cached_ = false;
  const Eigen::Isometry3d guess = config_.single_guess
                                      ? *config_.single_guess
                                      : initial_pose(*scene_, R_world_camera, 0.0, brick_, config_.model);
  {
    const StageTimer timer(est.times.model);
    const ModelInfo info = generate_model(brick_, guess, config_.model, *model_);
    icp_.set_model(model_, &info);
    est.view_angle = info.view_angle;
  }
  const Fit fit = register_points(guess, est);
  Silhouette sil;
  const Status status = check_fit(fit, sil);
  accept_fit(fit, sil, est);  // reported even when invalid: the single-shot baseline's own result
  est.valid = status == Status::ok;
  return status;
}

bool Tracker::fit_tracked(const Eigen::Isometry3d& T_predicted, Estimate& est) {
  // Model from the prediction (Fig. 6), ICP seeded by it, update (Fig. 7).
  prepare_model(T_predicted, est);
  const Fit fit = register_points(T_predicted, est);
  Silhouette sil;
  if (check_fit(fit, sil) != Status::ok) return false;
  bool accepted = false;
  {
    const StageTimer timer(est.times.filter);
    // eq. (6) and the matching step, in the filter's frame.
    const bool own_noise = config_.measurement_noise_from_fit && fit.refined;
    const Eigen::Matrix<double, 6, 6> R = own_noise ? measurement_noise(fit) : Eigen::Matrix<double, 6, 6>::Zero();
    accepted = filter_.update(transform_to_pose(T_filter_camera_ * fit.T_camera_brick), own_noise ? &R : nullptr);
  }
  if (!accepted) {
    est.observation_rejected = true;  // the matching step flagged an outlier (Fig. 9)
    return false;
  }
  accept_fit(fit, sil, est);
  est.valid = true;
  est.T_camera_brick = T_filter_camera_.inverse() * pose_to_transform(filter_.pose());
  return true;
}

Status Tracker::fit_reinitialise(const Eigen::Matrix3d& R_world_camera, Estimate& est) {
  // (Re-)initialisation (Fig. 9): the first frame, after a lost frame, or after an outlier.
  est.reinitialized = true;
  const Status status = initialise_and_fit(R_world_camera, est);
  if (status != Status::ok) return status;
  est.valid = true;
  {
    const StageTimer timer(est.times.filter);
    filter_.reset(transform_to_pose(T_filter_camera_ * est.T_camera_brick));
  }
  est.T_camera_brick = T_filter_camera_.inverse() * pose_to_transform(filter_.pose());
  return Status::ok;
}

Status Tracker::measure(const cv::Mat& rgb, const cv::Mat& depth, const Eigen::Matrix3d& R_world_camera,
                        const Eigen::Isometry3d& T_predicted, bool tracking, Estimate& est) {
  Status status = segment_and_project(rgb, depth, est);
  if (status != Status::ok) return status;
  switch (config_.mode) {
    case TrackerMode::single: return fit_single(R_world_camera, est);
    case TrackerMode::init: {
      status = initialise_and_fit(R_world_camera, est);
      est.valid = status == Status::ok;
      return status;
    }
    case TrackerMode::kf: break;
  }
  if (tracking) {
    if (fit_tracked(T_predicted, est)) return Status::ok;
    // The re-initialisation starts from the whole frame, not from the predicted region.
    if (est.used_roi) {
      est.roi = cv::Rect();
      status = segment_and_project(rgb, depth, est);
      if (status != Status::ok) return status;
    }
  }
  return fit_reinitialise(R_world_camera, est);
}

Estimate Tracker::update(const cv::Mat& rgb, const cv::Mat& depth, const Eigen::Isometry3d* T_world_camera,
                         double stamp) {
  const auto t_start = Clock::now();
  const double dt = check_inputs(rgb, depth, T_world_camera, stamp);
  const Eigen::Matrix3d R_world_camera =
      T_world_camera ? Eigen::Matrix3d(T_world_camera->linear()) : default_T_world_camera().linear();
  Estimate est;
  // The filter's frame: the world's, seen as a level camera, when the camera's pose in it is
  // known (the brick is static there), else the camera's. A change of frame starts again.
  const bool world = config_.mode == TrackerMode::kf && config_.world_frame_filter && T_world_camera;
  if (filter_.initialized() && world != filter_in_world_) filter_.forget();
  filter_in_world_ = world;
  T_filter_camera_ = world ? filter_frame_T_world() * *T_world_camera : Eigen::Isometry3d::Identity();
  est.world_filter = world;
  // Prediction (Fig. 7): the region to search and the pose to generate the model from.
  const bool tracking = config_.mode == TrackerMode::kf && filter_.initialized();
  Eigen::Isometry3d T_predicted = Eigen::Isometry3d::Identity();
  if (tracking) {
    const StageTimer timer(est.times.filter);
    filter_.predict(dt);  // eq. (3)-(5)
    T_predicted = T_filter_camera_.inverse() * pose_to_transform(filter_.pose());
    est.roi = predicted_roi(T_predicted);
  }
  finish(measure(rgb, depth, R_world_camera, T_predicted, tracking, est), est);
  if (T_world_camera && est.valid) est.T_world_brick = *T_world_camera * est.T_camera_brick;
  est.times.total = std::chrono::duration<double>(Clock::now() - t_start).count();
  return est;
}

}  // namespace brickfit
