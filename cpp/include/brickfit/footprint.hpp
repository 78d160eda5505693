// The split of one colour's points into bricks' parts, for the multi-brick detector
// (docs/multi_tracking.md, "Split what the colour joins"): by layer, by gaps in the footprint on
// the ground, by cuts where a part that is no rectangle steps, and each part's rectangle tiled
// with the known cross-section. The world frame has
// z up and the ground at z = 0; bricks lie flat on it or on other bricks.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "brickfit/brick.hpp"

namespace brickfit {

// (N, 3) points (or normals), row-major: the split's and the fits' input.
using PointRows = Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>;

struct FootprintConfig {
  // Metres the interior samples leave out of the footprint's width (two grid steps at the
  // part's range): added, half on each side, to a part's extents.
  double eroded = 0.0;
  // Points closer than about this on the ground join one part (it grows with range: a top
  // face seen at a grazing angle has its sampled rows far apart).
  double gap = 0.02;
  // The eye (world frame) and the grid's pitch over the focal length (radians): consecutive
  // sampled rows lie row_step r^2 / h apart on a top face (r the range, h the eye's height
  // over the face), so half of that along the line of sight is no misfit in the tiling.
  // row_step = 0: no such tolerance.
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  double row_step = 0.0;
  // A part that is no rectangle is cut in two where its footprint steps (bricks joined at a
  // corner, staggered, an L or a T; docs/multi_tracking.md): false, as before, for comparison.
  bool cut_steps = true;
  void validate() const;  // throws std::invalid_argument naming the field
};

// One layer's points of one colour that touch one another, their rectangle on the ground
// (axes u1 = (cos yaw90, sin yaw90) and u2 across, from `origin`, `extent` long along each)
// and its tiling with the brick's footprint.
struct FootprintPart {
  std::vector<std::int64_t> indices;  // into the points given
  int layer = 0;                      // 0 on the ground
  double yaw90 = 0.0;                 // the vertical faces' direction, modulo pi / 2
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d extent = Eigen::Vector2d::Zero();
  bool long_u1 = true;  // the brick's length lies along u1
  int m = 1;            // bricks along the length
  int n = 1;            // bricks across
  bool ambiguous = false;       // the tiling turned by 90 degrees explains the part as well
  double cost_u1_less_u2 = 0.0;  // the tiling's misfit with the length along u1, less along u2
  // Ends whose points lie at the image's border (low u1, high u1, low u2, high u2): the part
  // may go on beyond them.
  std::array<bool, 4> cut{};
};

// The values' range without the outermost `share` at each end (depth noise's outliers): the
// k-th smallest and largest, k = int(share (n - 1)). std::invalid_argument for no values or
// a share outside [0, 0.5).
std::pair<double, double> trimmed_range(std::vector<double> s, double share);

// Bricks of `size` along a side `extent` long: the nearest whole number; along a side cut by
// the image's border, every brick it shows more than 0.15 of.
int brick_count(double extent, double size, bool cut);

// About `count` of a component's samples (raster order), each kept in proportion to the area
// it stands for (z^2: a sample 2 m away covers four times the surface of one at 1 m): the
// first of every sum(z^2) / count of the running sum. `keep` gets their indices, `weight` how
// many samples each stands for, step / z^2 (at least one): the inverse of the share kept at its
// range. All of them (weight 1) when there are no more than `count`.
void thin_by_area(const float* z, std::size_t n, std::size_t count, std::vector<std::int64_t>& keep,
                  std::vector<double>& weight);

// points_world, normals_world: (N, 3), the normals zero where none was taken; at_border: N
// flags (empty: none at the border). The parts of each layer in order of the layers.
std::vector<FootprintPart> split_footprint(const PointRows& points_world, const PointRows& normals_world,
                                           const Brick& brick, const std::vector<std::uint8_t>& at_border,
                                           const FootprintConfig& config);

}  // namespace brickfit
