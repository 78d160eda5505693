// The multi-target tracker behind brickfit.MultiTracker (docs/multi_tracking.md,
// "Identities"): one filter per brick in the world frame (z up, the ground at z = 0) over its
// position and yaw, global association of each frame's detections with the predictions by the
// Hungarian method over Mahalanobis distances (gated by distance, yaw and colour), birth after
// birth_frames consecutive detections, coasting for coast_s, and the thesis's matching step
// (eq. 7-11: a detection far from a settled track is an outlier; reinit_after in a row restart
// the track from them).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "brickfit/refine.hpp"

namespace brickfit {

// A cost at or above this is a pair the gate forbids.
constexpr double kInfeasible = 1e9;

// The pairs (row, column) of least total cost, each row and column used at most once; pairs
// whose cost is kInfeasible or more are left out. `cost` is row-major rows x cols, finite and
// above -kInfeasible, or >= kInfeasible (else std::invalid_argument). Solved apart on each connected group of feasible
// pairs (Kuhn-Munkres with potentials, O(n^2 m) a group); sorted by row.
std::vector<std::pair<int, int>> linear_sum_assignment(const std::vector<double>& cost, int rows, int cols);

// r' S^-1 r for a symmetric positive definite 3x3 S (its Cholesky factor); infinity when S is
// not positive definite (no pair).
double mahalanobis3(const Eigen::Matrix3d& S, const Eigen::Vector3d& r);

// Whether two boxes of one size (length, width, height) overlap by more than `share` of a
// footprint (each measured in the other's frame, the larger taken): two boxes of one brick,
// not two bricks side by side or end to end, which touch but do not overlap.
bool boxes_overlap(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b, const Eigen::Vector3d& size,
                   double share = 0.25);

struct MultiTargetConfig {
  double gate = 3.0;          // Mahalanobis distance (sigmas) of an association
  double gate_floor = 0.02;   // m: the least position sigma the gate assumes
  double yaw_gate = 0.4363323129985824;  // rad (25 degrees)
  int birth_frames = 3;       // consecutive detections before a track is born
  double fuse_gate = 4.0;     // Mahalanobis distance (no floor) beyond which a detection is an outlier
  int reinit_after = 5;       // outliers in a row after which a track restarts from the detection
  double coast_s = 2.0;       // s: a track unseen this long is dropped
  // true: a brick stays put (a random walk of process_noise m/sqrt(s), rad for yaw); false:
  // constant velocity, process_noise in m/s^2
  bool static_motion = true;
  double process_noise = 0.005;
  double max_position_sigma = 0.01;  // m: a track is valid when every direction is this sure
  double max_yaw_sigma = 0.0349065850398866;  // rad (2 degrees)
  double occluded_below = 0.75;      // visible fraction under which a brick is occluded
  void validate() const;  // throws std::invalid_argument naming the field
};

// One detection, as the association needs it.
struct TargetDetection {
  int colour = 0;
  Eigen::Isometry3d T_world_brick = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();  // brick frame [x y z rx ry rz], finite
  bool constrained = false;  // every direction fixed (and the tiling sure)
  double in_image_fraction = 1.0;
  double visible_fraction = 1.0;
};

enum class TargetStatus { kTracked, kOccluded, kTruncated, kCoasting, kNew };

// One confirmed track in one frame.
struct TargetTrack {
  int id = -1;
  int colour = 0;
  bool valid = false;  // seen and fused this frame, every direction sure, once fixed by a constrained detection
  Eigen::Isometry3d T_world_brick = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Zero();  // brick frame
  TargetStatus status = TargetStatus::kNew;
  double visible_fraction = 0.0;  // 0 when coasting
  int age = 0;                    // frames since birth
  int detection = -1;             // this frame's detection (index), -1 when coasting
};

class MultiTargetTracker {
 public:
  // sizes: per colour (length, width, height), metres.
  MultiTargetTracker(std::vector<Eigen::Vector3d> sizes, const MultiTargetConfig& config);

  void reset();  // forgets every track; identities start again from 0
  // Every track's filter predicted dt seconds on; last frame's detections forgotten.
  void predict(double dt);
  // Per colour, the yaws (world, rad) of the born tracks a constrained detection went into:
  // they settle a part's ambiguous tiling.
  std::vector<std::vector<double>> prior_yaws() const;
  // This frame's detections associated, fused, born and merged.
  void associate(const std::vector<TargetDetection>& detections, double stamp);
  // The confirmed tracks (births given their ids), sorted by id.
  std::vector<TargetTrack> report(const Eigen::Isometry3d& T_world_camera);

  std::size_t size() const { return states_.size(); }  // tracks held, tentative ones included
  std::size_t size_of_colours() const { return sizes_.size(); }

 private:
  // [x, y, z, yaw] (world frame) and their rates, yaw modulo pi (a box's symmetry).
  struct Filter {
    Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Zero();
    Eigen::Matrix<double, 8, 8> P = Eigen::Matrix<double, 8, 8>::Zero();
  };
  struct State {
    int colour = 0;
    Filter filter;
    int hits = 1;
    int id = -1;  // -1 until born
    double last_seen = 0.0;
    int age = 0;
    std::array<double, 2> rotation_var{};  // the last detection's rx, ry variances
    int outliers = 0;                      // detections in a row left out by the matching step
    bool fused = false;                    // this frame's detection went into the filter
    bool constrained_seen = false;         // a detection that fixed every direction went in once
    bool needs_whole = false;  // restarted: trusted again only after a whole brick in view went in
    int displaced = 0;         // frames in a row an unmatched detection lay over this unseen track
    int detection_index = -1;   // this frame's detection, -1 when none
    TargetDetection detection;  // (a copy of it)
  };
  using Measurement = std::pair<Eigen::Vector4d, Eigen::Matrix4d>;

  Filter start(const Measurement& zR) const;
  void predict(Filter& f, double dt) const;
  static Eigen::Vector4d residual(const Filter& f, const Eigen::Vector4d& z);
  static void update(Filter& f, const Measurement& zR);
  static Measurement measurement(const TargetDetection& d, const double* yaw);
  bool whole(const TargetDetection& d) const;
  std::vector<State> one_track_per_brick(std::vector<State> states) const;

  std::vector<Eigen::Vector3d> sizes_;
  MultiTargetConfig cfg_;
  std::vector<State> states_;
  int next_id_ = 0;
};

}  // namespace brickfit
