#include "brickfit/part_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTileSigma = 0.004;       // m: the least uncertainty of a centre that the tiling of a row fixes
constexpr double kPartSlack = 0.03;        // m, plus 3 % of the size: a tile this much shorter than a brick is the whole brick
constexpr double kPositionFloor = 0.003;   // m: the least position sigma a detection claims (depth noise is correlated)
constexpr double kDepthFloorShare = 0.5;   // ... and at least this share of the depth noise at the brick's range
constexpr double kYawFloor = 0.5 * M_PI / 180.0;
constexpr int kFacePoints = 8;             // face_support's points on a face
constexpr double kFaceBand = 0.03;         // m: within this of its plane
constexpr double kFreeVariance = 1e6;      // m^2: a direction nothing fixed (capped in the detection)
constexpr double kFarSideFade = 0.25;      // cosine to the line of sight under which an axis's far side fades out
constexpr double kCoveredTile = 0.6;       // of a brick: a shorter tile under a layer is a near end
constexpr double kRowSmall = 1e-6;

using Rows = PointRows;

// How much shorter than whole bricks a side may be and still be whole bricks.
double slack_of(double size) { return kPartSlack + 0.03 * size; }

// The cell of [0, count) that x (in cells) falls in, clamped before the cast (a far point
// cannot overflow an int).
int cell_of(double x, int count) {
  if (!(x > 0.0)) return 0;  // (NaN too)
  return static_cast<int>(std::min(std::floor(x), static_cast<double>(count - 1)));
}

void check_tiles(int m, int n, const char* where) {
  if (m < 1 || n < 1 || static_cast<long long>(m) * n > kMaxTiles) {
    throw std::invalid_argument(std::string(where) + ": expected 1 to " + std::to_string(kMaxTiles) +
                                " tiles (bricks along times across), got " + std::to_string(m) + " x " + std::to_string(n));
  }
}

// A fitted pose put where a brick can lie: flat (roll and pitch, free where few points were
// seen, set to 0) on the ground or on a layer (its centre at (layer + 1/2) height); none when
// the fit is further than a quarter height from there (it explains no brick).
std::optional<Eigen::Isometry3d> on_layer(const Eigen::Isometry3d& T_world_fit, int layer, const Brick& brick) {
  const double z = (layer + 0.5) * brick.height;
  if (!(std::abs(T_world_fit.translation().z() - z) < brick.height / 4)) return std::nullopt;
  return planar_transform(T_world_fit.translation().x(), T_world_fit.translation().y(), z, planar_yaw(T_world_fit));
}

// The fit's covariance with the directions no seen face fixes made free.
Matrix6d free_where_unseen(Matrix6d cov, const std::array<bool, 2>& support) {
  for (int j = 0; j < 2; ++j) {
    if (support[static_cast<std::size_t>(j)]) continue;
    cov.row(j).setZero();
    cov.col(j).setZero();
    cov(j, j) = kFreeVariance;
  }
  return cov;
}

// Along the brick's length (x) and across it (y) the depth may leave a fit free (a side face
// hidden by the touching neighbour, an end face seen grazing) where the tiling of the part
// fixes the centre: the two fused, each weighted by its information.
void fuse_with_tiling(Eigen::Isometry3d& T_world_fit, Matrix6d& cov, const Eigen::Isometry3d& T_world_tile,
                      const std::array<double, 2>& tile_sigma) {
  const Eigen::Vector3d offset = T_world_fit.linear().transpose() * (T_world_tile.translation() - T_world_fit.translation());
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  for (int j = 0; j < 2; ++j) {
    const double var_r = cov(j, j), var_t = tile_sigma[static_cast<std::size_t>(j)] * tile_sigma[static_cast<std::size_t>(j)];
    if (!std::isfinite(var_t) || !std::isfinite(var_r) || var_r <= 0) continue;
    const double w = var_r / (var_r + var_t);  // the tile's weight
    delta[j] = w * offset[j];
    const double keep = std::sqrt(1.0 - w);
    cov.row(j) *= keep;
    cov.col(j) *= keep;
  }
  T_world_fit.translation() += T_world_fit.linear() * delta;
}

// The tiling's guess with its place along each axis that no seen face fixes replaced by the
// middle of the points' extent along the fit's axes (less the outermost 0.5 %). On the side
// facing the eye the face's points, even grazing ones, reach the edge; on the far side the
// last interior sample of the top face lies one sample short of it: that side is extended by
// the spacing of the samples there (pixel_angle: the grid's pitch over the focal length;
// across the line of sight r of it, along it r^2 / h, r the range and h the eye's height over
// the top of a box `height` high).
Eigen::Isometry3d extent_guess(const Eigen::Isometry3d& T_world_fit, Eigen::Isometry3d T, const std::array<bool, 2>& support,
                               const Rows& world, const std::vector<std::int64_t>& rows, const Eigen::Vector3d& eye,
                               double pixel_angle, double height) {
  const Eigen::Matrix3d R = T_world_fit.linear();
  const Eigen::Vector3d c = T_world_fit.translation();
  const Eigen::Vector3d view = c - eye;
  const double r = view.norm();
  const double h = std::max(0.1, eye.z() - (c.z() + height / 2));  // the eye over the top face
  const Eigen::Vector2d ground = view.head<2>() / std::max(1e-9, view.head<2>().norm());
  for (int j = 0; j < 2; ++j) {
    if (support[static_cast<std::size_t>(j)] || rows.size() < 3) continue;
    const Eigen::Vector3d u = R.col(j);
    std::vector<double> s(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) s[k] = (world.row(rows[k]).transpose() - c).dot(u);
    auto [lo, hi] = trimmed_range(std::move(s), 0.005);
    const double along = u.head<2>().dot(ground);  // > 0: the +j side is the far one
    // the spacing of the samples along u there; an axis across the line of sight has no far
    // side (both of its faces grazing alike): the extension fades to 0 towards it
    double spacing = pixel_angle * r * std::hypot(std::sqrt(std::max(0.0, 1.0 - along * along)), along * r / h);
    spacing *= std::min(1.0, std::abs(along) / kFarSideFade);
    if (along > 0) {
      hi += spacing;
    } else {
      lo -= spacing;
    }
    T.translation() += (c + 0.5 * (lo + hi) * u - T.translation()).dot(u) * u;
  }
  return T;
}

// One tile's fit and its tiling (the per-tile path).
struct TileFit {
  Eigen::Isometry3d T_world_fit;
  Matrix6d covariance;
  std::array<bool, 2> support;
  double inlier_ratio;
  int points;
  Eigen::Isometry3d T_world_guess;
  const TileHypothesis* tile;
  std::array<double, 2> tile_sigma;
};

// The tiles of one part lie whole bricks apart: where the depth fixed some of them along an
// axis (their outer face seen) and not others (between touching neighbours), the others' tiles
// take the seen ones' offset from their tiles, the weighted mean of the others' (each tile
// leaves itself out: its own fit is fused with its tile after). A tile's extent-based place
// is a few centimetres off where the part's outer face is a noisy grazing one.
void share_row_offsets(std::vector<TileFit>& fits) {
  if (fits.size() < 2) return;
  std::vector<TileFit> out = fits;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const TileFit& f = fits[k];
    for (std::size_t j = 0; j < 2; ++j) {
      if (!std::isfinite(f.tile_sigma[j])) continue;  // a part of a brick along j
      const Eigen::Vector3d u = f.T_world_guess.linear().col(static_cast<int>(j));
      double num = 0.0, den = 0.0;
      for (std::size_t i = 0; i < fits.size(); ++i) {
        const TileFit& g = fits[i];
        if (i == k || !g.support[j] || !std::isfinite(g.tile_sigma[j])) continue;
        const double var = std::max(g.covariance(static_cast<int>(j), static_cast<int>(j)), kTileSigma * kTileSigma);
        num += (g.T_world_fit.translation() - g.T_world_guess.translation()).dot(u) / var;
        den += 1.0 / var;
      }
      if (den > 0.0) {
        out[k].T_world_guess.translation() += (num / den) * u;
        out[k].tile_sigma[j] = std::sqrt(1.0 / den + kTileSigma * kTileSigma);  // and the spacing's own error
      }
    }
  }
  fits = std::move(out);
}

class PartFitter {
 public:
  PartFitter(const FootprintPart& part, const ColourPoints& points, const Brick& brick, const CameraIntrinsics& camera,
             const Eigen::Isometry3d& T_world_camera, const PartFitConfig& config)
      : part_(part), pts_(points), brick_(brick), camera_(camera), T_world_camera_(T_world_camera),
        T_camera_world_(T_world_camera.inverse()), eye_(T_world_camera.translation()), cfg_(config) {}

  // A part that is whole bricks side by side (or end to end), every side a whole number of
  // bricks long (to slack_of each) and no end at the image's border: the row fitted as one box
  // of their joint size (its touching faces are hidden, its outer faces fix it), each brick's
  // pose the row's, offset by its place in it. None when the part is not such a row.
  std::optional<std::vector<PartDetection>> fit_row(const std::vector<TileHypothesis>& tiles, bool long_u1) const {
    // (a row's sides are whole bricks, so the under-a-layer shift, which only moves tiles
    // shorter than 0.6 of a brick, never touches them)
    if (tiles.size() < 2) return std::nullopt;
    for (const auto& t : tiles) {
      if (t.slack[0] != 0.0 || t.slack[1] != 0.0) return std::nullopt;
    }
    const double e1 = part_.extent.x(), e2 = part_.extent.y();
    const double e_long = long_u1 ? e1 : e2, e_across = long_u1 ? e2 : e1;
    const double m_d = std::nearbyint(e_long / brick_.length), n_d = std::nearbyint(e_across / brick_.width);
    if (!(m_d * n_d <= kMaxTiles)) return std::nullopt;  // (the tiling's count was checked; this is no row of it)
    const int m = std::max(1, static_cast<int>(m_d)), n = std::max(1, static_cast<int>(n_d));
    const bool cut = std::any_of(part_.cut.begin(), part_.cut.end(), [](bool b) { return b; });
    if (m * n < 2 || cut || std::abs(e_long - m * brick_.length) > slack_of(brick_.length) * m ||
        std::abs(e_across - n * brick_.width) > slack_of(brick_.width) * n) {
      return std::nullopt;
    }
    Brick row = brick_;
    row.length = m * brick_.length;
    row.width = n * brick_.width;
    const Eigen::Vector2d u1(std::cos(part_.yaw90), std::sin(part_.yaw90)), u2(-u1.y(), u1.x());
    const Eigen::Vector2d u_long = long_u1 ? u1 : u2;
    const Eigen::Vector2d centre = part_.origin + e1 / 2 * u1 + e2 / 2 * u2;
    Eigen::Isometry3d T_world_row_guess = planar_transform(centre.x(), centre.y(), (part_.layer + 0.5) * brick_.height,
                                                           std::atan2(u_long.y(), u_long.x()));
    const std::vector<std::int64_t>& idx = part_.indices;
    const std::size_t every = std::max<std::size_t>(1, idx.size() / (2 * static_cast<std::size_t>(cfg_.max_fit_points)));
    std::vector<std::int64_t> fit;
    for (std::size_t k = 0; k < idx.size(); k += every) fit.push_back(pts_.inner[static_cast<std::size_t>(idx[k])]);
    const RefineResult res = refine(fit, row, T_camera_world_ * T_world_row_guess);
    if (!res.ok || res.inlier_ratio < cfg_.min_inlier_ratio) return std::nullopt;
    const std::optional<Eigen::Isometry3d> on = on_layer(T_world_camera_ * res.T_camera_brick, part_.layer, brick_);
    if (!on) return std::nullopt;
    Eigen::Isometry3d T_world_row = *on;
    const double miss_long = std::abs(e_long - m * brick_.length), miss_across = std::abs(e_across - n * brick_.width);
    const std::array<double, 2> row_sigma{std::max(kTileSigma, miss_long), std::max(kTileSigma, miss_across)};
    const std::array<bool, 2> support =
        face_support(T_world_row, Eigen::Vector3d(row.length, row.width, row.height), pts_.world, pts_.normals, idx, eye_);
    // where no face fixed the fit, the row lies over its points' extent, measured along the
    // fit's own axes (the part's rectangle is turned by its vertical faces' few-degree error,
    // which moves the centre of a part with a hidden corner by centimetres)
    T_world_row_guess = extent_guess(T_world_row, T_world_row_guess, support, pts_.world, idx, eye_,
                                     cfg_.step / camera_.fx, row.height);
    Matrix6d cov_row = free_where_unseen(res.covariance, support);
    fuse_with_tiling(T_world_row, cov_row, T_world_row_guess, row_sigma);
    const double sig_yaw = std::sqrt(std::max(cov_row(5, 5), 0.0));
    // the points of each brick: those over its place in the row
    std::vector<std::vector<std::int64_t>> members(static_cast<std::size_t>(m * n));
    const Eigen::Matrix2d R2 = T_world_row.linear().topLeftCorner<2, 2>();
    for (const std::int64_t k : idx) {
      const Eigen::Vector2d rel = R2.transpose() * (pts_.world.row(k).head<2>().transpose() - T_world_row.translation().head<2>());
      const int i = cell_of(rel.x() / brick_.length + m / 2.0, m);
      const int j = cell_of(rel.y() / brick_.width + n / 2.0, n);
      members[static_cast<std::size_t>(i * n + j)].push_back(pts_.inner[static_cast<std::size_t>(k)]);
    }
    std::vector<PartDetection> out;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) {
        const auto& mem = members[static_cast<std::size_t>(i * n + j)];
        if (static_cast<int>(mem.size()) < cfg_.min_points) continue;
        const Eigen::Vector3d offset((i + 0.5 - m / 2.0) * brick_.length, (j + 0.5 - n / 2.0) * brick_.width, 0.0);
        Eigen::Isometry3d T_world_brick = T_world_row;
        T_world_brick.translation() += T_world_row.linear() * offset;
        Matrix6d cov = cov_row;
        // the row's yaw uncertainty moves a brick off its centre by its lever arm
        cov(0, 0) += (offset.y() * sig_yaw) * (offset.y() * sig_yaw);
        cov(1, 1) += (offset.x() * sig_yaw) * (offset.x() * sig_yaw);
        out.push_back(detection(mem, T_camera_world_ * T_world_brick, cov, static_cast<int>(fit.size()), res.inlier_ratio,
                                {0.0, 0.0}));
      }
    }
    return out;
  }

  // One tile's points refined against one brick, the fit's covariance with the directions no
  // seen face fixes made free; none when the fit fails or explains no brick.
  std::optional<TileFit> refine_tile(const TileHypothesis& tile) const {
    const std::size_t every = std::max<std::size_t>(1, tile.points.size() / static_cast<std::size_t>(cfg_.max_fit_points));
    std::vector<std::int64_t> fit;
    for (std::size_t k = 0; k < tile.points.size(); k += every) fit.push_back(pts_.inner[static_cast<std::size_t>(tile.points[k])]);
    const RefineResult res = refine(fit, brick_, T_camera_world_ * tile.T_world_guess);
    if (!res.ok || res.inlier_ratio < cfg_.min_inlier_ratio) return std::nullopt;
    const std::optional<Eigen::Isometry3d> on = on_layer(T_world_camera_ * res.T_camera_brick, part_.layer, brick_);
    if (!on) return std::nullopt;
    const std::array<bool, 2> support = face_support(
        *on, Eigen::Vector3d(brick_.length, brick_.width, brick_.height), pts_.world, pts_.normals, tile.points, eye_);
    return TileFit{*on, free_where_unseen(res.covariance, support), support, res.inlier_ratio,
                   static_cast<int>(fit.size()), tile.T_world_guess, &tile, tile.sigma};
  }

  PartDetection from_tile(const TileFit& f) const {
    Eigen::Isometry3d T = f.T_world_fit;
    Matrix6d cov = f.covariance;
    fuse_with_tiling(T, cov, f.T_world_guess, f.tile_sigma);
    std::vector<std::int64_t> members(f.tile->points.size());
    for (std::size_t k = 0; k < members.size(); ++k) members[k] = pts_.inner[static_cast<std::size_t>(f.tile->points[k])];
    return detection(members, T_camera_world_ * T, cov, f.points, f.inlier_ratio, f.tile->slack);
  }

 private:
  RefineResult refine(const std::vector<std::int64_t>& rows, const Brick& brick, const Eigen::Isometry3d& guess) const {
    Cloud cloud;
    cloud.resize(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const float* p = pts_.points_camera + 3 * rows[k];
      cloud[k].x = p[0];
      cloud[k].y = p[1];
      cloud[k].z = p[2];
    }
    return refine_pose(cloud, {}, brick, camera_, guess, cfg_.refine);
  }

  // The detection's covariance bounded (no direction surer than the part's slack along it,
  // nor than the floors; none less sure than the seen points allow: the centre is within a
  // brick's length of them) and the share of its silhouette seen.
  PartDetection detection(const std::vector<std::int64_t>& members, const Eigen::Isometry3d& T_camera_brick, Matrix6d cov,
                          int points, double inlier_ratio, const std::array<double, 2>& slack) const {
    cov = cov.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
    const double cap = (2.0 * brick_.length) * (2.0 * brick_.length);
    // the floor grows with the depth noise at the brick's range (its errors are correlated
    // over the brick's points: averaging them does not take it away)
    const double z = T_camera_brick.translation().z();
    const double sigma_z = cfg_.refine.depth_sigma_a + cfg_.refine.depth_sigma_b * (z - 0.4) * (z - 0.4);
    const double position_floor = std::max(kPositionFloor, kDepthFloorShare * sigma_z);
    const double floors[3] = {slack[0], slack[1], 0.0};
    for (int j = 0; j < 3; ++j) {
      if (!(cov(j, j) < cap)) {
        cov.row(j).setZero();
        cov.col(j).setZero();
        cov(j, j) = cap;
      }
      cov(j, j) = std::max({cov(j, j), floors[j] * floors[j], position_floor * position_floor});
    }
    const double quarter = (M_PI / 2) * (M_PI / 2);
    for (int j = 3; j < 6; ++j) {
      if (!(cov(j, j) < quarter)) {
        cov.row(j).setZero();
        cov.col(j).setZero();
        cov(j, j) = quarter;
      }
    }
    cov(5, 5) = std::max(cov(5, 5), kYawFloor * kYawFloor);
    // the tile's samples (border ones in proportion) over the whole brick's silhouette
    const Silhouette sil = box_silhouette(camera_, 0.5 * Eigen::Vector3d(brick_.length, brick_.width, brick_.height), T_camera_brick);
    const double expected = sil.area / (cfg_.step * cfg_.step);
    double seen = 0.0;
    for (const std::int64_t k : members) seen += pts_.weights[k];
    seen *= pts_.scale;
    PartDetection d;
    d.T_camera_brick = T_camera_brick;
    d.T_world_brick = T_world_camera_ * T_camera_brick;
    d.covariance = cov;
    d.points = points;
    d.visible_fraction = expected > 0 ? std::min(1.0, seen / expected) : 0.0;
    d.in_image_fraction = sil.in_image;
    d.inlier_ratio = inlier_ratio;
    const Eigen::Matrix<double, 6, 1> sig = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
    d.constrained = sig.allFinite() && sig.head<3>().maxCoeff() <= cfg_.max_position_sigma && sig[5] <= cfg_.max_yaw_sigma;
    return d;
  }

  const FootprintPart& part_;
  const ColourPoints& pts_;
  const Brick& brick_;
  const CameraIntrinsics& camera_;
  const Eigen::Isometry3d T_world_camera_, T_camera_world_;
  const Eigen::Vector3d eye_;
  const PartFitConfig& cfg_;
};

}  // namespace

void PartFitConfig::validate() const {
  auto check = [](bool ok, const char* name, const std::string& expected, double got) {
    if (!ok) throw std::invalid_argument(std::string("PartFitConfig.") + name + ": expected " + expected + ", got " + std::to_string(got));
  };
  check(step >= 1 && step <= 64, "step", "a grid pitch in [1, 64] pixels", step);
  check(min_points >= 1, "min_points", "an integer >= 1", min_points);
  check(max_fit_points >= 1, "max_fit_points", "an integer >= 1", max_fit_points);
  check(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0, "min_inlier_ratio", "a share in [0, 1]", min_inlier_ratio);
  check(max_position_sigma > 0.0 && std::isfinite(max_position_sigma), "max_position_sigma", "a positive number",
        max_position_sigma);
  check(max_yaw_sigma > 0.0 && std::isfinite(max_yaw_sigma), "max_yaw_sigma", "a positive number", max_yaw_sigma);
  refine.validate();
}

std::array<bool, 2> face_support(const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& size, const Rows& points_world,
                                 const Rows& normals_world, const std::vector<std::int64_t>& rows,
                                 const Eigen::Vector3d& eye_world) {
  const Eigen::Matrix3d R = T_world_box.linear();
  const Eigen::Vector3d c = T_world_box.translation();
  const Eigen::Vector3d to_eye = R.transpose() * (eye_world - c);
  const Eigen::Vector3d half = size / 2.0;
  std::array<int, 2> on{0, 0};
  const double side[2] = {to_eye.x() >= 0 ? 1.0 : -1.0, to_eye.y() >= 0 ? 1.0 : -1.0};
  for (const std::int64_t k : rows) {
    const Eigen::Vector3d P = R.transpose() * (points_world.row(k).transpose() - c);  // box frame
    if (!(P.z() < half.z() - 0.02)) continue;  // on the top face
    const Eigen::Vector3d N = R.transpose() * normals_world.row(k).transpose();  // zero where none was taken
    for (int j = 0; j < 2; ++j) {
      const int o = 1 - j;
      on[static_cast<std::size_t>(j)] += std::abs(P[j] - side[j] * half[j]) < kFaceBand && std::abs(P[o]) < half[o] - 0.02 &&
                                         std::abs(N[o]) < 0.8;
    }
  }
  return {on[0] >= kFacePoints, on[1] >= kFacePoints};
}

std::vector<TileHypothesis> tile_hypotheses(const FootprintPart& part, const ColourPoints& points, const Brick& brick,
                                            const Eigen::Vector3d& eye_world, std::optional<bool> long_u1_given,
                                            bool covered) {
  const Eigen::Vector2d u1(std::cos(part.yaw90), std::sin(part.yaw90)), u2(-u1.y(), u1.x());
  const double e1 = part.extent.x(), e2 = part.extent.y();
  int m = part.m, n = part.n;
  const bool long_u1 = long_u1_given.value_or(part.long_u1);
  if (long_u1 != part.long_u1) {
    const bool cut1 = part.cut[0] || part.cut[1], cut2 = part.cut[2] || part.cut[3];
    m = brick_count(long_u1 ? e1 : e2, brick.length, long_u1 ? cut1 : cut2);
    n = brick_count(long_u1 ? e2 : e1, brick.width, long_u1 ? cut2 : cut1);
  }
  check_tiles(m, n, "part");
  const Eigen::Vector2d u_long = long_u1 ? u1 : u2, u_across = long_u1 ? u2 : u1;
  const double e_long = long_u1 ? e1 : e2, e_across = long_u1 ? e2 : e1;
  // A side that is whole bricks long (to within slack_of each) is tiled with the bricks' own
  // size, centred on the side (its two ends are measured with the same noise, so its middle
  // is surer than either end); a shorter one is shared out among its tiles. An end cut by the
  // image's border is not the part's end: the tiles start from the other.
  Eigen::Vector2d origin = part.origin;
  double tile[2] = {std::max(e_long / m, kRowSmall), std::max(e_across / n, kRowSmall)};
  const std::array<bool, 2> cut_long = long_u1 ? std::array<bool, 2>{part.cut[0], part.cut[1]}
                                               : std::array<bool, 2>{part.cut[2], part.cut[3]};
  const std::array<bool, 2> cut_across = long_u1 ? std::array<bool, 2>{part.cut[2], part.cut[3]}
                                                 : std::array<bool, 2>{part.cut[0], part.cut[1]};
  const double extents[2] = {e_long, e_across};
  const int counts[2] = {m, n};
  const double sizes[2] = {brick.length, brick.width};
  const std::array<bool, 2> cuts[2] = {cut_long, cut_across};
  const Eigen::Vector2d axes[2] = {u_long, u_across};
  for (int k = 0; k < 2; ++k) {
    const bool whole = std::abs(extents[k] - counts[k] * sizes[k]) < slack_of(sizes[k]) * counts[k];
    const bool cut = cuts[k][0] || cuts[k][1];
    if (!(whole || cut)) continue;
    double shift;
    if (cuts[k][0] && !cuts[k][1]) {
      shift = extents[k] - counts[k] * sizes[k];  // anchored at the high end
    } else if (cuts[k][1] && !cuts[k][0]) {
      shift = 0.0;  // anchored at the low end
    } else {
      shift = (extents[k] - counts[k] * sizes[k]) / 2;
    }
    origin += shift * axes[k];
    tile[k] = sizes[k];
  }
  std::vector<std::vector<std::int64_t>> cells(static_cast<std::size_t>(m * n));
  for (const std::int64_t k : part.indices) {
    const Eigen::Vector2d rel = points.world.row(k).head<2>().transpose() - origin;
    const int i = cell_of(rel.dot(u_long) / tile[0], m);
    const int j = cell_of(rel.dot(u_across) / tile[1], n);
    cells[static_cast<std::size_t>(i * n + j)].push_back(k);
  }
  const double yaw = std::atan2(u_long.y(), u_long.x());
  const double z = (part.layer + 0.5) * brick.height;
  const double miss_long = std::abs(e_long - m * brick.length) / m, miss_across = std::abs(e_across - n * brick.width) / n;
  const double sigma[2] = {miss_long < slack_of(brick.length) ? std::max(kTileSigma, miss_long) : kInf,
                           miss_across < slack_of(brick.width) ? std::max(kTileSigma, miss_across) : kInf};
  std::vector<TileHypothesis> out;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      auto& sel = cells[static_cast<std::size_t>(i * n + j)];
      if (sel.size() < 3) continue;
      Eigen::Vector2d centre = origin + (i + 0.5) * tile[0] * u_long + (j + 0.5) * tile[1] * u_across;
      // A tile shorter than the brick is a part of it. Under a next layer (`covered`), along an
      // axis that points at the eye (a top face hidden under the next layer leaves the near
      // face) the brick's centre lies half a brick behind the seen side. Across the line of
      // sight the hidden side is unknown: the centre is anywhere the brick still covers the
      // seen part, uniformly, a standard deviation of slack / sqrt(12) (the local fit's
      // covariance cannot know it).
      Eigen::Vector2d to_eye = eye_world.head<2>() - centre;
      to_eye /= std::max(1e-9, to_eye.norm());
      TileHypothesis h;
      for (int k = 0; k < 2; ++k) {
        if (tile[k] >= sizes[k] - slack_of(sizes[k])) continue;
        const double toward = to_eye.dot(axes[k]);
        if (covered && tile[k] < kCoveredTile * sizes[k] && std::abs(toward) > 0.5) {
          centre -= (toward > 0 ? 1.0 : -1.0) * (sizes[k] - tile[k]) / 2 * axes[k];
        } else {
          h.slack[static_cast<std::size_t>(k)] = (sizes[k] - tile[k]) / std::sqrt(12.0);
        }
      }
      h.sigma = {h.slack[0] == 0.0 ? sigma[0] : kInf, h.slack[1] == 0.0 ? sigma[1] : kInf};
      h.T_world_guess = planar_transform(centre.x(), centre.y(), z, yaw);
      h.points = std::move(sel);
      out.push_back(std::move(h));
    }
  }
  return out;
}

std::vector<PartDetection> fit_part(const FootprintPart& part, const ColourPoints& points, const Brick& brick,
                                    const CameraIntrinsics& camera, const Eigen::Isometry3d& T_world_camera,
                                    std::optional<bool> long_u1, bool covered, const PartFitConfig& config) {
  const Eigen::Index M = static_cast<Eigen::Index>(points.inner.size());
  if (points.world.rows() != M || points.normals.rows() != M) {
    throw std::invalid_argument("fit_part: expected world and normals rows for every interior sample (" + std::to_string(M) +
                                "), got " + std::to_string(points.world.rows()) + " and " + std::to_string(points.normals.rows()));
  }
  for (const std::int64_t k : part.indices) {
    if (k < 0 || k >= M) throw std::invalid_argument("part.indices: expected indices into the interior samples [0, " +
                                                     std::to_string(M) + "), got " + std::to_string(k));
  }
  for (const std::int64_t k : points.inner) {
    if (k < 0 || static_cast<std::size_t>(k) >= points.count) {
      throw std::invalid_argument("inner: expected indices into the points [0, " + std::to_string(points.count) + "), got " +
                                  std::to_string(k));
    }
  }
  const std::vector<TileHypothesis> tiles =
      tile_hypotheses(part, points, brick, T_world_camera.translation(), long_u1, covered);
  const PartFitter fitter(part, points, brick, camera, T_world_camera, config);
  if (auto row = fitter.fit_row(tiles, long_u1.value_or(part.long_u1))) return std::move(*row);
  std::vector<TileFit> fits;
  for (const auto& tile : tiles) {
    if (static_cast<int>(tile.points.size()) < config.min_points) continue;
    if (auto f = fitter.refine_tile(tile)) fits.push_back(*f);
  }
  share_row_offsets(fits);
  std::vector<PartDetection> out;
  out.reserve(fits.size());
  for (const auto& f : fits) out.push_back(fitter.from_tile(f));
  return out;
}

}  // namespace brickfit
