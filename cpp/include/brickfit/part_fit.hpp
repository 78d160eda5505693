// One part of a colour's points (footprint.hpp's split) fitted as bricks, for the multi-brick
// detector (docs/multi_tracking.md, "Split what the colour joins" and "Partial views"): the
// part's tiles as brick hypotheses, a row of whole bricks fitted as one box, every other tile
// refined against one brick, each fit trusted only along the axes whose camera-side vertical
// face was seen and fused with the tiling elsewhere. The world frame has z up and the ground at
// z = 0; bricks lie flat on it or on other bricks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/footprint.hpp"
#include "brickfit/pose.hpp"
#include "brickfit/refine.hpp"

namespace brickfit {

// The most tiles (bricks along times across) a part may have: more is no stockpile's (a part's
// extents of kilometres, say) and is an error, not an allocation.
constexpr int kMaxTiles = 10000;

struct PartFitConfig {
  int step = 2;                   // px: the labeller's grid pitch
  int min_points = 25;            // interior points a hypothesis needs
  int max_fit_points = 400;       // points a hypothesis is refined with (evenly sub-sampled)
  double min_inlier_ratio = 0.7;  // of a hypothesis's points within refine.inlier_distance
  double max_position_sigma = 0.01;  // m: a detection is constrained when every direction is this sure
  double max_yaw_sigma = 0.0349065850398866;  // rad (2 degrees)
  RefineConfig refine;
  void validate() const;  // throws std::invalid_argument naming the field
};

// The points of one colour in a frame, as the detector holds them.
struct ColourPoints {
  const float* points_camera = nullptr;  // (N, 3) row-major, every sample kept
  std::size_t count = 0;                 // N
  const double* weights = nullptr;       // N: the grid samples each kept one stands for
  double scale = 1.0;                    // every sample's weight over the interior ones'
  std::vector<std::int64_t> inner;       // the interior samples (M), into points_camera
  // (M, 3) world frame, the interior samples and their normals (zero where none was taken)
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> world, normals;
};

// One brick the part's points support.
struct PartDetection {
  Eigen::Isometry3d T_world_brick = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_camera_brick = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Zero();  // brick frame [x y z rx ry rz], finite and bounded
  int points = 0;                          // points it was refined with
  double visible_fraction = 0.0;           // samples seen over the whole silhouette's
  double in_image_fraction = 0.0;          // of the silhouette's area inside the image
  double inlier_ratio = 0.0;
  bool constrained = false;  // every direction within the config's sigmas
};

// A tile of a part as a brick hypothesis: the guess (T_world_guess), its points (into the
// interior ones), how sure the tiling is of the centre along the brick's length and across it
// (one sigma, m; infinite where the side is a part of a brick's) and the standard deviation of
// where a part's brick lies along the sides it is shorter than the brick (0 along whole ones).
struct TileHypothesis {
  Eigen::Isometry3d T_world_guess = Eigen::Isometry3d::Identity();
  std::vector<std::int64_t> points;
  std::array<double, 2> sigma{};
  std::array<double, 2> slack{};
};

// The part's tiles. long_u1: the length's direction when a prior gave it (else the part's
// own); covered: a layer lies on this part (a short tile pointing at the eye is the near end of
// a brick whose top is hidden).
std::vector<TileHypothesis> tile_hypotheses(const FootprintPart& part, const ColourPoints& points, const Brick& brick,
                                            const Eigen::Vector3d& eye_world, std::optional<bool> long_u1,
                                            bool covered);

// Whether the box's vertical face that looks at the eye, along its x (length) and along its y,
// was seen: at least 8 points within 3 cm of its plane, below the top face and off the other
// axis's faces, whose normals do not point along the other axis. Only then does the depth fix
// the box along that axis (the interior samples stop a grid step short of the box's edges).
std::array<bool, 2> face_support(const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& size,
                                 const PointRows& points_world, const PointRows& normals_world,
                                 const std::vector<std::int64_t>& rows, const Eigen::Vector3d& eye_world);

// Every brick of the part: a row of whole bricks fitted as one box when it is one, else each
// tile refined alone (T_world_camera: the frame's camera pose). std::invalid_argument for
// indices out of range, world rows missing, or more than kMaxTiles tiles.
std::vector<PartDetection> fit_part(const FootprintPart& part, const ColourPoints& points, const Brick& brick,
                                    const CameraIntrinsics& camera, const Eigen::Isometry3d& T_world_camera,
                                    std::optional<bool> long_u1, bool covered, const PartFitConfig& config);

}  // namespace brickfit
