// The brick tracker: the thesis's whole pipeline (Fig. 2, 6, 7, 9) frame by frame, in the
// three modes the thesis compares (its Fig. 12).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/checks.hpp"
#include "brickfit/icp.hpp"
#include "brickfit/kalman.hpp"
#include "brickfit/model.hpp"
#include "brickfit/refine.hpp"
#include "brickfit/segmentation.hpp"

namespace brickfit {

enum class TrackerMode {
  single,  // ICP from a fixed guess every frame: the single-shot baseline
  init,    // the initialisation module + ICP every frame (Init+ICP)
  kf,      // multi-shot: predict, model from the prediction, ICP seeded by it, update
};
TrackerMode parse_mode(const std::string& name);  // "single" | "init" | "kf"
std::string mode_name(TrackerMode mode);
extern const char* const kModeNames[3];  // the modes' names, in the enum's order

// What became of a frame.
enum class Status {
  ok,              // a valid estimate
  no_brick,        // no component of the brick's colour large enough
  truncated,       // the brick touches the image border (TrackerConfig.reject_truncated)
  too_few_points,  // too few of its pixels have depth
  fit_rejected,    // the fit failed the checks (RMS, inliers, silhouette)
  not_converged,   // ICP stopped at its iteration cap, or the refinement did not converge
};
std::string status_name(Status status);

// The filter frame of a world-frame filter: the world (z up) seen as a level camera looking
// along the world's x (x = -y_world, y = -z_world, z = x_world), so that a brick lying on the
// ground has the filter's regular angles (pose.hpp) there as in front of a level camera.
Eigen::Isometry3d filter_frame_T_world();

struct TrackerConfig {
  TrackerMode mode = TrackerMode::kf;
  ModelConfig model;
  IcpConfig icp;
  // The registered pose refined against the box and the colour silhouette, with a pose
  // covariance (refine.hpp); refine.enabled = false is the thesis's registration alone.
  RefineConfig refine;
  KalmanConfig kalman;
  // kf: when update() is given T_world_camera, the filter runs in the world frame (the brick
  // is static there while the camera moves); without it, in the camera frame (the thesis's).
  bool world_frame_filter = true;
  // kf: the filter's measurement noise is the refined fit's own covariance (mapped to the
  // filter's pose variables) plus measurement_noise_floor, instead of eq. (6)'s fixed
  // KalmanConfig.r: the filter then trusts each direction as much as the fit could fix it.
  // Unused when the refinement is off.
  bool measurement_noise_from_fit = true;
  // Variances added to it: [x y z] m^2 and [alpha beta theta] rad^2 (1 mm, 0.3 deg): model
  // and calibration errors the fit's covariance does not see.
  std::array<double, 6> measurement_noise_floor{{1e-6, 1e-6, 1e-6, 2.7e-5, 2.7e-5, 2.7e-5}};
  // Colour thresholds (docs/faults.md). By default the brick's hue and saturation window is
  // kept but a pixel's value (brightness, 0-255) need only clear the sensor's noise floor,
  // value_floor: below it hue and saturation are noise; above it they hold in shadow, on a
  // brick's dark faces and under-exposed (the thesis's value >= 50 loses the brick at x0.4
  // exposure and in hard shadow: bench/faults.py). thesis_thresholds = true uses the brick's
  // HSV window as it is.
  bool thesis_thresholds = false;
  int value_floor = 20;
  // Classify colours with a lookup table over all RGB colours (colour_table.hpp; built once per
  // window, about 0.1 s, at construction) instead of converting the region to HSV each frame:
  // the same pixels, faster. false: the conversion (the thesis's way; bench/tracking_rate.py
  // times both).
  bool colour_table = true;
  // Pixels classified per searched region (segmentation.hpp's Segmenter::set_budget): the
  // region is sampled on a grid whose step keeps it to about this many, the brick's edges found
  // at full resolution along the sampled rows and columns, so the cost no longer grows with
  // the brick's apparent size. 0: every pixel of the region (the thesis's way). Needs
  // colour_table (with the HSV conversion every pixel is classified).
  int segmentation_budget = 4096;
  int min_pixels = 50;       // smallest component that counts as a brick
  int mask_erosion = 2;      // pixels taken off the component's border before back-projection
  int min_points = 30;       // fewest 3D points to attempt a fit
  // The segmented points are sub-sampled on a pixel grid to at most this many. Sampled
  // segmentation (segmentation_budget > 0) holds them close to it at every distance, so the
  // fit's cost does not change with the brick's apparent size either.
  int max_points = 320;
  float min_depth = 0.2f;    // metres; depth outside [min_depth, max_depth] is no data
  float max_depth = 10.0f;
  // A fit whose RMS exceeds max_rms (metres) times max(1, distance to the brick in metres)
  // is rejected: depth noise grows with distance (RMS measured 4.4 mm at 1 m, 7 mm at 2 m,
  // 11-15 mm at 3 m; wrong fits at 1 m: 15-17 mm).
  double max_rms = 0.015;
  double min_inlier_ratio = 0.6;   // share of points within the correspondence distance
  // The fitted brick's silhouette must overlap the segmented component this much
  // (intersection over union): RMS alone passes a brick fitted turned by 90 degrees.
  double min_silhouette_iou = 0.8;
  // ...and each side of its bounding box must lie within this share of the segmented box's
  // larger side (at least 8 px) of the matching side of the segmented box: the overlap alone
  // misses a long brick slid along its length (measured: 8-12 cm on the 1.8 m brick end-on).
  double max_silhouette_offset = 0.1;
  int min_silhouette_offset_pixels = 8;  // ...but never less than this
  // A fitted or predicted brick with a corner nearer than this (metres, along the optical
  // axis) is behind or at the camera: no silhouette, no predicted region.
  double min_corner_depth = 0.05;
  // A brick cut by the image border has an unobservable extent: ICP slides it along the
  // hidden part (measured: 10-15 cm on the 1.2 m and 1.8 m bricks at 1 m). Such frames are
  // invalid ("truncated") unless this is false, when they are fitted and flagged.
  bool reject_truncated = true;
  double roi_margin = 0.3;         // kf: predicted box grown by this share of its size...
  int roi_margin_pixels = 12;      // ...plus this many pixels on every side
  double frame_interval = 1.0 / 30.0;  // seconds, when update() gets no time stamp
  bool yaw_hypotheses = true;  // initialisation also tries yaw + pi/2 (beyond the thesis)
  // kf: the last model (and its kd-tree) is reused while the view angle has moved less than
  // this and the same faces face the camera; 0 regenerates it every frame, as the thesis.
  double model_reuse_angle = 2.0 * M_PI / 180.0;
  // single mode: the fixed guess. Unset: the brick flat, yaw 0, at the points' mean.
  std::optional<Eigen::Isometry3d> single_guess;
  void validate() const;
};

// Seconds spent in each stage of the last update.
struct StageTimes {
  double segmentation = 0, back_projection = 0, model = 0, icp = 0, refine = 0, filter = 0, total = 0;
};

struct Estimate {
  bool valid = false;
  bool reinitialized = false;         // kf: the initialisation module ran this frame
  bool observation_rejected = false;  // kf: the matching step discarded the ICP pose
  bool used_roi = false;              // segmentation searched only the predicted region
  bool truncated = false;             // the brick's pixels touch the image border
  Status status = Status::no_brick;
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();  // the estimate
  Eigen::Isometry3d T_camera_brick_icp = Eigen::Isometry3d::Identity();  // ICP's own
  Eigen::Isometry3d T_camera_brick_fit = Eigen::Isometry3d::Identity();  // refined (= ICP's if not)
  // The estimate in the world frame, when update() was given T_world_camera and the frame is
  // valid (else identity).
  Eigen::Isometry3d T_world_brick = Eigen::Isometry3d::Identity();
  // kf: the filter's state after this frame, in its frame: the camera's, or (world_filter)
  // the world's seen as a level camera, frames.md's "filter frame".
  State12 state = State12::Zero();
  Covariance12 covariance = Covariance12::Zero();
  bool world_filter = false;
  // The fitted pose's covariance, brick frame, [x y z rx ry rz] (refine.hpp); zero when the
  // refinement is off. depth_only_sigma: what depth alone would have given (its weak axes).
  Matrix6d pose_covariance = Matrix6d::Zero();
  Vector6d depth_only_sigma = Vector6d::Zero();
  bool refined = false;
  int outline_points = 0;      // silhouette pixels used by the refinement
  double edge_rms = 0.0;       // pixels, outline to fitted outline
  int refine_iterations = 0;   // Gauss-Newton steps of the accepted fit's refinement
  // metres, eq. (12) from the points to the model within the correspondence distance, at the
  // pose returned by the fit: to the exact box when refined, else ICP's (the thesis's own
  // direction, model to points: Tracker::thesis_rms)
  double rms = 0.0;
  double inlier_ratio = 0.0;   // share of the points within the correspondence distance
  bool icp_converged = false;  // ICP stopped on its criteria, before max_iterations
  // kf: the brick touched the predicted region's border, so it was looked for in the whole frame
  bool region_clipped = false;
  double silhouette_iou = 0.0; // of the fitted brick's outline and the segmented pixels
  int silhouette_offset = 0;   // pixels, the largest gap between the two bounding boxes' sides
  int iterations = 0;          // ICP iterations (all hypotheses together)
  int pixel_count = 0;
  int point_count = 0;
  long long classified_pixels = 0;  // pixels whose colour the segmentation looked up this frame
  double view_angle = 0.0;     // beta + gamma of the model used (model.hpp)
  cv::Rect bbox;               // the brick's pixels' bounding box
  cv::Rect roi;                // the region searched
  StageTimes times;
};

class Tracker {
 public:
  Tracker(const CameraIntrinsics& camera, const Brick& brick, const TrackerConfig& config = {});

  // rgb: CV_8UC3 in RGB order; depth: CV_32FC1 in metres (0 or NaN = no data), aligned;
  // both of the intrinsics' size. T_world_camera: the camera's pose in a world frame whose
  // z axis points up (odometry will do: the filter tolerates its drift), or null: then the
  // default attitude (default_T_world_camera) is assumed for the initialisation and the
  // filter runs in the camera frame. stamp: the frame's time in seconds, or NaN to assume
  // config.frame_interval.
  Estimate update(const cv::Mat& rgb, const cv::Mat& depth,
                  const Eigen::Isometry3d* T_world_camera = nullptr,
                  double stamp = std::numeric_limits<double>::quiet_NaN());
  void reset();

  // eq. (12) in the thesis's own direction, for the last valid fit: over every point of the
  // brick model generated at the fitted pose (est.T_camera_brick_fit), the distance to its
  // closest segmented point, all of the component's pixels back-projected from `depth` (the
  // last frame's; the eroded component), without a distance cut. (Estimate.rms runs the other
  // way: from each of the sub-sampled points to the model, within the correspondence distance.) On demand
  // (a kd-tree over the dense points: a few milliseconds), not in update(). NaN without a fit.
  double thesis_rms(const cv::Mat& depth) const;

  const Segmenter& segmenter() const { return segmenter_; }
  const Cloud& scene_points() const { return *scene_; }  // the last frame's points
  const Cloud& model_points() const { return *model_; }  // the last model (brick frame)
  const CameraIntrinsics& camera() const { return camera_; }
  const Brick& brick() const { return brick_; }
  const TrackerConfig& config() const { return config_; }

 private:
  struct Silhouette {
    double iou = 0.0;
    int offset = 0;
  };
  // One registration: ICP from a guess, then the refinement (when enabled).
  struct Fit {
    IcpResult icp;
    RefineResult refine;
    Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();  // the refined pose
    bool refined = false;    // the refinement ran and gave T_camera_brick
    bool converged = false;  // the refinement's (when enabled), else ICP's before its cap
    // The depth's agreement at T_camera_brick: to the exact box when refined, else ICP's.
    double rms = 0.0, inlier_ratio = 0.0;
  };
  Fit register_points(const Eigen::Isometry3d& guess, Estimate& est);
  // The measurement noise for the filter from a refined fit (measurement_noise_from_fit).
  Eigen::Matrix<double, 6, 6> measurement_noise(const Fit& fit) const;
  // ok when converged, with RMS, inlier share and silhouette agreement within bounds;
  // writes the silhouette's figures.
  Status check_fit(const Fit& fit, Silhouette& silhouette);
  void accept_fit(const Fit& fit, const Silhouette& silhouette, Estimate& est);
  Silhouette silhouette(const Eigen::Isometry3d& T_camera_brick);
  // The initialisation module (Fig. 9) followed by ICP; the status of the best hypothesis.
  Status initialise_and_fit(const Eigen::Matrix3d& R_world_camera, Estimate& est);
  cv::Rect predicted_roi(const Eigen::Isometry3d& T_camera_brick) const;
  // The brick's 8 corners in pixels; false if one is behind (or at) the camera.
  bool project_corners(const Eigen::Isometry3d& T_camera_brick, std::array<Eigen::Vector2d, 8>& uv) const;
  // kf: generates the model for T (Fig. 6) unless the cached one still fits; sets the ICP's.
  void prepare_model(const Eigen::Isometry3d& T_camera_brick, Estimate& est);

  // The steps of update(): check the inputs and return the prediction interval; segment
  // (the predicted region first, kf); then one fit per mode, each returning the status.
  double check_inputs(const cv::Mat& rgb, const cv::Mat& depth, const Eigen::Isometry3d* T_world_camera,
                      double stamp);
  SegmentationResult detect(const cv::Mat& rgb, Estimate& est);
  // Segments (the region in est.roi, then the whole frame if the brick is not there or is
  // cut by the region's border) and back-projects the brick's pixels.
  Status segment_and_project(const cv::Mat& rgb, const cv::Mat& depth, Estimate& est);
  Status measure(const cv::Mat& rgb, const cv::Mat& depth, const Eigen::Matrix3d& R_world_camera,
                 const Eigen::Isometry3d& T_predicted, bool tracking, Estimate& est);
  Status fit_single(const Eigen::Matrix3d& R_world_camera, Estimate& est);
  // kf: the fit seeded by the prediction and the filter's update; false if not accepted.
  bool fit_tracked(const Eigen::Isometry3d& T_predicted, Estimate& est);
  // kf: the initialisation module, and the filter restarted from its pose.
  Status fit_reinitialise(const Eigen::Matrix3d& R_world_camera, Estimate& est);
  // Stamps the status and the filter's state on the estimate; an invalid frame loses the track.
  Estimate& finish(Status status, Estimate& est);
  void lose_track();

  CameraIntrinsics camera_;
  Brick brick_;
  TrackerConfig config_;
  Segmenter segmenter_;
  IcpRegistration icp_;
  KalmanFilter filter_;
  Cloud::Ptr scene_;
  Cloud::Ptr model_;
  std::vector<Eigen::Vector2f> outline_;  // the component's outline pixels, for the refinement
  std::vector<cv::Point> hull_;           // the fitted box's silhouette (convex hull), in pixels
  HsvRange colour_;                       // the window segmented: the brick's, with config's value floor
  // This frame's filter frame in the camera's: identity, or the world's (world_frame_filter).
  Eigen::Isometry3d T_filter_camera_ = Eigen::Isometry3d::Identity();
  bool filter_in_world_ = false;  // the frame the filter was started in
  std::optional<Eigen::Isometry3d> last_fit_;  // the last valid fit, for thesis_rms()
  double last_stamp_ = std::numeric_limits<double>::quiet_NaN();
  bool model_cached_ = false;         // model_ and the ICP's kd-tree match the two below
  Eigen::Vector3i model_signs_ = Eigen::Vector3i::Zero();  // signs of the camera in the brick frame
  double model_view_angle_ = 0.0;
};

}  // namespace brickfit
