#include "brickfit/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <tuple>

namespace brickfit {

namespace {

constexpr double kFootprintCell = 0.01;  // m: the ground raster's least cell
constexpr double kLayerMargin = 0.02;    // m: a top face this far below a layer's top still belongs to it
constexpr double kEdgeMargin = 0.005;    // m: other points this little above a layer's top are its edge
constexpr int kMinSideNormals = 20;      // vertical faces' samples that fix a part's yaw
constexpr double kAmbiguousCost = 0.15;  // tilings this close in misfit explain a part equally
constexpr double kCutSliver = 0.15;      // of a brick: less than this at the border is not counted
constexpr double kPi = 3.14159265358979323846;
constexpr double kTrim = 0.005;          // of a part's points at each end left out of its extents (depth noise)
constexpr double kCutArea = 0.3;         // of a brick's footprint: the least a cut must leave out of a part's rectangle
constexpr double kRectangleFill = 0.9;   // of its rectangle a part fills that is not tried for a cut
constexpr double kWholeSlackCap = 0.25;  // of a brick: the most a side of whole bricks may miss them by
constexpr double kCutYawAgreement = 0.5; // the faces' mean direction (of 4 theta) at least this long to cut
constexpr double kCutRowTol = 0.01;      // m: the rows' tolerance (half their spacing) beyond which no part is cut
constexpr std::size_t kMinCutPoints = 5; // points a cut's part needs
constexpr std::size_t kMaxParts = 64;    // a cut that would give a colour more parts than this is not made

using Rows = PointRows;

// Indices (into xy) of the footprint's connected parts: points closer than about `gap` join
// (a raster of gap / 2 cells, each point's cell grown by one, 8-connected).
std::vector<std::vector<std::int64_t>> connected_parts(const std::vector<Eigen::Vector2d>& xy, double gap) {
  const std::size_t n = xy.size();
  Eigen::Vector2d lo = xy[0], hi = xy[0];
  for (const auto& p : xy) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double cell = std::max(kFootprintCell, gap / 2.0);
  const Eigen::Vector2d span = (hi - lo) / cell;
  if ((span.x() + 1.0) * (span.y() + 1.0) > 4e6) {  // a footprint over 20 m wide: not bricks; one part
    std::vector<std::vector<std::int64_t>> all(1, std::vector<std::int64_t>(n));
    for (std::size_t i = 0; i < n; ++i) all[0][i] = static_cast<std::int64_t>(i);
    return all;
  }
  std::vector<Eigen::Vector2i> cells(n);
  int w = 0, h = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cells[i] = Eigen::Vector2i(static_cast<int>(std::floor((xy[i].x() - lo.x()) / cell)),
                               static_cast<int>(std::floor((xy[i].y() - lo.y()) / cell)));
    w = std::max(w, cells[i].x() + 1);
    h = std::max(h, cells[i].y() + 1);
  }
  cv::Mat grid = cv::Mat::zeros(h + 2, w + 2, CV_8U);
  for (const auto& c : cells) grid.at<std::uint8_t>(c.y() + 1, c.x() + 1) = 255;
  cv::dilate(grid, grid, cv::Mat::ones(3, 3, CV_8U));
  cv::Mat labels;
  const int count = cv::connectedComponents(grid, labels, 8, CV_32S);  // (one part: label 1, every point)
  std::vector<std::vector<std::int64_t>> out(static_cast<std::size_t>(count - 1));
  for (std::size_t i = 0; i < n; ++i) {
    const int label = labels.at<int>(cells[i].y() + 1, cells[i].x() + 1);
    out[static_cast<std::size_t>(label - 1)].push_back(static_cast<std::int64_t>(i));
  }
  return out;
}

// The sum of the unit vectors at 4 theta of the vertical faces' normals (theta their angle):
// its direction over 4 is theirs modulo pi / 2, its length over their count how well they agree.
Eigen::Vector2d four_theta_sum(const std::vector<Eigen::Vector2d>& side_normals) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const auto& v : side_normals) {
    const double theta = std::atan2(v.y(), v.x());
    sum += Eigen::Vector2d(std::cos(4.0 * theta), std::sin(4.0 * theta));
  }
  return sum;
}

// The vertical faces' direction modulo pi / 2: the circular mean of 4 theta of their normals
// when enough were seen, else the footprint's smallest enclosing rectangle.
double yaw90_of(const std::vector<Eigen::Vector2d>& xy, const std::vector<Eigen::Vector2d>& side_normals) {
  if (static_cast<int>(side_normals.size()) >= kMinSideNormals) {
    const Eigen::Vector2d sum = four_theta_sum(side_normals);
    return std::atan2(sum.y(), sum.x()) / 4.0;
  }
  std::vector<cv::Point2f> pts;
  pts.reserve(xy.size());
  for (const auto& p : xy) pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  const double angle = cv::minAreaRect(pts).angle * kPi / 180.0;
  const double r = std::fmod(angle, kPi / 2.0);
  return r < 0.0 ? r + kPi / 2.0 : r;
}

// A side's misfit in brick sizes: `excess` (its extent less its tiles') beyond `tol`;
// `longer_only`: a side shorter than its tiles is none.
double miss(double excess, double size, double tol, bool longer_only) {
  if (longer_only) excess = std::max(0.0, excess);
  return std::max(0.0, std::abs(excess) - tol) / size;
}

// A tiling of a rectangle with the brick's footprint: the length along u1 (long_a) or u2, m
// bricks along the length, n across, and its misfit (brick sizes).
struct Tiling {
  double cost;
  bool long_a;
  int m, n;
};

// The rectangle `extent` (along u1, u2) tiled with the length along u1 (long_a) or along u2;
// cut1, cut2: a side along u1 / u2 cut by the image's border; tol: misfits along u1 / u2 that
// are none (the sampled rows' spacing).
Tiling tiling(const Eigen::Vector2d& extent, const Brick& brick, bool long_a, bool cut1, bool cut2,
              const Eigen::Vector2d& tol) {
  const double e_long = long_a ? extent.x() : extent.y();
  const double e_across = long_a ? extent.y() : extent.x();
  const bool c_long = long_a ? cut1 : cut2, c_across = long_a ? cut2 : cut1;
  const double t_long = long_a ? tol.x() : tol.y(), t_across = long_a ? tol.y() : tol.x();
  const int m = brick_count(e_long, brick.length, c_long);
  const int n = brick_count(e_across, brick.width, c_across);
  const double d_long = e_long - m * brick.length, d_across = e_across - n * brick.width;
  // a side longer than the tiles is a misfit; a shorter one may be a part hidden
  const double cost = miss(d_long, brick.length, t_long, true) + miss(d_across, brick.width, t_across, true) +
                      (c_long ? 0.0 : 0.5 * miss(d_long, brick.length, t_long, false)) +
                      (c_across ? 0.0 : 0.5 * miss(d_across, brick.width, t_across, false));
  return {cost, long_a, m, n};
}

// The least misfit of the two ways round.
double tiling_cost(const Eigen::Vector2d& extent, const Brick& brick, bool cut1, bool cut2, const Eigen::Vector2d& tol) {
  return std::min(tiling(extent, brick, true, cut1, cut2, tol).cost, tiling(extent, brick, false, cut1, cut2, tol).cost);
}

// Which way round the brick's footprint tiles the rectangle best (the part's long_u1, m, n,
// ambiguous and cost_u1_less_u2); returns the best tiling's misfit.
double tile(FootprintPart& part, const Brick& brick, bool cut1, bool cut2, const Eigen::Vector2d& tol) {
  const Tiling fits[2] = {tiling(part.extent, brick, true, cut1, cut2, tol), tiling(part.extent, brick, false, cut1, cut2, tol)};
  part.cost_u1_less_u2 = fits[0].cost - fits[1].cost;
  const Tiling& best = fits[1].cost < fits[0].cost ? fits[1] : fits[0];  // a stable sort's first
  const Tiling& other = &best == &fits[0] ? fits[1] : fits[0];
  part.long_u1 = best.long_a;
  part.m = best.m;
  part.n = best.n;
  part.ambiguous = other.cost - best.cost < kAmbiguousCost;
  return best.cost;
}

// One part's description and what its cut needs: the points along its axes, the rows'
// tolerance and the best tiling's misfit.
struct Described {
  FootprintPart part;
  std::vector<double> s1, s2;  // each point along u1, u2
  double lo1 = 0.0, hi1 = 0.0, lo2 = 0.0, hi2 = 0.0;  // their ranges less the outermost kTrim (no erosion)
  Eigen::Vector2d tol = Eigen::Vector2d::Zero();
  double cost = 0.0;
  // the vertical faces agree on one direction (modulo pi / 2): at least kMinSideNormals of
  // them, the mean of 4 theta's unit vectors at least kCutYawAgreement long
  bool faces_agree = false;
};

// The rectangle, its cut sides and tiling of the points `indices` (of one layer, touching);
// their yaw90 measured (none given) or the part's they were cut from (a cut's premise: both
// sides' bricks lie along its axes).
Described describe(std::vector<std::int64_t> indices, int lay, const Rows& points_world, const Rows& normals_world,
                   const std::vector<std::uint8_t>& side, const Brick& brick, const std::vector<std::uint8_t>& at_border,
                   const FootprintConfig& config, std::optional<double> yaw90) {
  Described d;
  FootprintPart& part = d.part;
  part.layer = lay;
  part.indices = std::move(indices);
  const auto& idx = part.indices;
  const std::size_t n = idx.size();
  std::vector<Eigen::Vector2d> xy(n), side_normals;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    xy[k] = points_world.row(idx[k]).head<2>().transpose();
    centroid += xy[k];
    if (side[static_cast<std::size_t>(idx[k])]) side_normals.emplace_back(normals_world(idx[k], 0), normals_world(idx[k], 1));
  }
  centroid /= static_cast<double>(n);
  part.yaw90 = yaw90 ? *yaw90 : yaw90_of(xy, side_normals);
  d.faces_agree = static_cast<int>(side_normals.size()) >= kMinSideNormals &&
                  four_theta_sum(side_normals).norm() >= kCutYawAgreement * static_cast<double>(side_normals.size());
  const Eigen::Vector2d u1(std::cos(part.yaw90), std::sin(part.yaw90)), u2(-u1.y(), u1.x());
  std::vector<double>& s1 = d.s1;
  std::vector<double>& s2 = d.s2;
  s1.resize(n);
  s2.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    s1[k] = xy[k].dot(u1);
    s2[k] = xy[k].dot(u2);
  }
  // the extents without the outermost 0.5 % (depth noise); the interior samples stop a
  // grid step short of the silhouette's edge on each side
  std::tie(d.lo1, d.hi1) = trimmed_range(s1, kTrim);
  std::tie(d.lo2, d.hi2) = trimmed_range(s2, kTrim);
  double lo1 = d.lo1, hi1 = d.hi1, lo2 = d.lo2, hi2 = d.hi2;
  lo1 -= config.eroded / 2;
  hi1 += config.eroded / 2;
  lo2 -= config.eroded / 2;
  hi2 += config.eroded / 2;
  part.extent = Eigen::Vector2d(hi1 - lo1, hi2 - lo2);
  part.origin = lo1 * u1 + lo2 * u2;
  if (config.row_step > 0.0) {
    Eigen::Vector2d view = centroid - config.eye.head<2>();
    const double h = std::max(0.1, config.eye.z() - (lay + 1) * brick.height);
    const double spacing = config.row_step * (view.squaredNorm() + h * h) / h;
    view /= std::max(1e-9, view.norm());
    d.tol = Eigen::Vector2d(0.5 * spacing * std::abs(view.dot(u1)), 0.5 * spacing * std::abs(view.dot(u2)));
  }
  if (!at_border.empty()) {
    // a side is cut when over a fifth of its outermost 5 % (+ 1 cm) lies at the border
    const double tol1 = 0.05 * part.extent.x() + 0.01, tol2 = 0.05 * part.extent.y() + 0.01;
    std::array<int, 4> in{}, at{};
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
      const bool b = at_border[static_cast<std::size_t>(idx[k])] != 0;
      any |= b;
      const bool sel[4] = {s1[k] < lo1 + tol1, s1[k] > hi1 - tol1, s2[k] < lo2 + tol2, s2[k] > hi2 - tol2};
      for (int j = 0; j < 4; ++j) {
        in[j] += sel[j];
        at[j] += sel[j] && b;
      }
    }
    if (any) {
      for (int j = 0; j < 4; ++j) part.cut[j] = in[j] > 0 && at[j] > 0.2 * in[j];
    }
  }
  d.cost = tile(part, brick, part.cut[0] || part.cut[1], part.cut[2] || part.cut[3], d.tol);
  return d;
}

// Whether a rectangle `extent` long (along u1, u2) is whole bricks one way round: each side
// within 3 cm + 3 % of its bricks' length each (the row fit's slack), and never a quarter of
// a brick or more (on a side of many bricks the slack would otherwise pass any extent). A
// part of a brick (its top hidden under a next layer, an occluder's bite) is not.
bool whole_bricks(const Eigen::Vector2d& extent, const Brick& brick) {
  auto side = [](double e, double size) {
    const double count = std::max(1.0, std::nearbyint(e / size));
    return std::abs(e - count * size) <= std::min((0.03 + 0.03 * size) * count, kWholeSlackCap * size);
  };
  return (side(extent.x(), brick.length) && side(extent.y(), brick.width)) ||
         (side(extent.x(), brick.width) && side(extent.y(), brick.length));
}

// The share of the part's rectangle its footprint fills: its points rasterised along u1, u2
// in `cell`s, each cell grown by one (as the connected parts are), over the rectangle's
// cells. 1 (never cut) for a rectangle too large to draw: no bricks' (as connected_parts).
double rectangle_fill(const Described& d, double cell, double eroded) {
  const double x0 = d.lo1 - eroded / 2, y0 = d.lo2 - eroded / 2;
  const double w = (d.hi1 - d.lo1 + eroded) / cell, h = (d.hi2 - d.lo2 + eroded) / cell;
  if (!((w + 1.0) * (h + 1.0) <= 4e6)) return 1.0;
  const int cols = std::max(1, static_cast<int>(std::ceil(w))), rows = std::max(1, static_cast<int>(std::ceil(h)));
  cv::Mat grid = cv::Mat::zeros(rows + 2, cols + 2, CV_8U);
  for (std::size_t k = 0; k < d.s1.size(); ++k) {
    const double x = (d.s1[k] - x0) / cell, y = (d.s2[k] - y0) / cell;
    if (!(x >= 0.0 && x < cols && y >= 0.0 && y < rows)) continue;  // (the trimmed outliers)
    grid.at<std::uint8_t>(static_cast<int>(y) + 1, static_cast<int>(x) + 1) = 255;
  }
  cv::dilate(grid, grid, cv::Mat::ones(3, 3, CV_8U));
  return cv::countNonZero(grid(cv::Rect(1, 1, cols, rows))) / static_cast<double>(cols * rows);
}

// A part that is no rectangle cut in two by a line along one of its axes: two bricks joined
// at a corner, staggered side by side or end to end, an L or a T, which no tiling of the whole
// rectangle fits (two touching boxes of one yaw always lie on either side of such a line).
// Only a part that fills less than kRectangleFill of its rectangle, wholly in the image, seen
// near enough (half its top's sampled rows' spacing along either axis at most kCutRowTol;
// no such bound without an eye, row_step 0) and whose vertical faces agree on a direction
// is tried. The cut taken
// leaves out the most of the part's rectangle (in brick footprints) less the misfit of the
// two rectangles it leaves (brick sizes: the tie-breaker that puts the line between the
// bricks, not a centimetre into one); it must leave out at least kCutArea of a footprint, and
// both its sides must be whole bricks (whole_bricks): a row whose top is partly hidden (under
// a next layer, behind an occluder) is not cut, nor a brick with a bite out of it.
// Every line between two of the part's points (sorted along each axis; the sides' ranges
// across from running minima and maxima: O(n log n)) is tried.
// None when no cut does.
std::optional<std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>>> cut_at_step(
    const Described& d, const Brick& brick, const FootprintConfig& config) {
  const FootprintPart& part = d.part;
  const std::size_t n = part.indices.size();
  const double footprint = brick.length * brick.width;
  const double whole = part.extent.x() * part.extent.y();
  if (n < 2 * kMinCutPoints || whole < (1.0 + kCutArea) * footprint) return std::nullopt;
  // a part cut by the image's border, or seen too far off (half its top's sampled rows'
  // spacing along one of its axes over kCutRowTol), shows no reliable outline; one whose
  // vertical faces disagree (bricks at yaws other than a multiple of pi / 2 apart, or too few
  // faces seen) no one pair of axes to cut along
  if (std::any_of(part.cut.begin(), part.cut.end(), [](bool c) { return c; }) || d.tol.maxCoeff() > kCutRowTol ||
      !d.faces_agree) {
    return std::nullopt;
  }
  if (rectangle_fill(d, std::max(kFootprintCell, config.gap / 2.0), config.eroded) >= kRectangleFill) return std::nullopt;
  const double least = 0.5 * brick.width;  // a side narrower than this is no brick's
  // the points within the part's rectangle (less its outermost kTrim each way, as its extents)
  const double lo1 = d.lo1, hi1 = d.hi1, lo2 = d.lo2, hi2 = d.hi2;
  std::vector<std::size_t> in;
  in.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (d.s1[k] >= lo1 && d.s1[k] <= hi1 && d.s2[k] >= lo2 && d.s2[k] <= hi2) in.push_back(k);
  }
  const std::size_t m = in.size();
  if (m < 2 * kMinCutPoints) return std::nullopt;
  double best_score = -std::numeric_limits<double>::infinity(), best_at = 0.0;
  int best_axis = -1;
  std::vector<double> along(m), across(m), lo_a(m + 1), hi_a(m + 1), lo_b(m + 1), hi_b(m + 1);
  for (int axis = 0; axis < 2; ++axis) {
    const std::vector<double>& s_along = axis == 0 ? d.s1 : d.s2;
    const std::vector<double>& s_across = axis == 0 ? d.s2 : d.s1;
    std::vector<std::size_t> order = in;
    std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return s_along[i] < s_along[j]; });
    for (std::size_t k = 0; k < m; ++k) {
      along[k] = s_along[order[k]];
      across[k] = s_across[order[k]];
    }
    // the range across of the first k points (lo_a, hi_a) and of the points from k on (lo_b, hi_b)
    const double inf = std::numeric_limits<double>::infinity();
    lo_a[0] = inf, hi_a[0] = -inf, lo_b[m] = inf, hi_b[m] = -inf;
    for (std::size_t k = 0; k < m; ++k) {
      lo_a[k + 1] = std::min(lo_a[k], across[k]);
      hi_a[k + 1] = std::max(hi_a[k], across[k]);
      lo_b[m - 1 - k] = std::min(lo_b[m - k], across[m - 1 - k]);
      hi_b[m - 1 - k] = std::max(hi_b[m - k], across[m - 1 - k]);
    }
    // every line between two points (distinct along the axis) with kMinCutPoints and a
    // side at least `least` long on either side
    for (std::size_t k = kMinCutPoints; k + kMinCutPoints <= m; ++k) {
      if (!(along[k] > along[k - 1])) continue;
      const double la = along[k - 1] - along[0] + config.eroded, lb = along[m - 1] - along[k] + config.eroded;
      if (la < least || lb < least) continue;
      const double wa = hi_a[k] - lo_a[k] + config.eroded, wb = hi_b[k] - lo_b[k] + config.eroded;
      const Eigen::Vector2d ea = axis == 0 ? Eigen::Vector2d(la, wa) : Eigen::Vector2d(wa, la);
      const Eigen::Vector2d eb = axis == 0 ? Eigen::Vector2d(lb, wb) : Eigen::Vector2d(wb, lb);
      const double saved = (whole - ea.prod() - eb.prod()) / footprint;
      if (saved < kCutArea || !whole_bricks(ea, brick) || !whole_bricks(eb, brick)) {
        continue;
      }
      // (no side of the part is at the image's border: none is cut)
      const double score = saved - tiling_cost(ea, brick, false, false, d.tol) - tiling_cost(eb, brick, false, false, d.tol);
      if (score > best_score) {
        best_score = score;
        best_axis = axis;
        best_at = 0.5 * (along[k - 1] + along[k]);
      }
    }
  }
  if (best_axis < 0) return std::nullopt;
  const std::vector<double>& s_along = best_axis == 0 ? d.s1 : d.s2;
  std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>> pieces;
  for (std::size_t k = 0; k < n; ++k) (s_along[k] < best_at ? pieces.first : pieces.second).push_back(part.indices[k]);
  return pieces;
}

}  // namespace

std::pair<double, double> trimmed_range(std::vector<double> s, double share) {
  if (s.empty()) throw std::invalid_argument("trimmed_range: expected at least one value, got none");
  if (!(share >= 0.0 && share < 0.5)) throw std::invalid_argument("trimmed_range: expected a share in [0, 0.5), got " + std::to_string(share));
  const std::size_t n = s.size();
  const std::size_t k = static_cast<std::size_t>(share * static_cast<double>(n - 1));
  if (k == 0) {
    const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
    return {*lo, *hi};
  }
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
  const double lo = s[k];
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n - 1 - k), s.end());
  return {lo, s[n - 1 - k]};
}

void FootprintConfig::validate() const {
  if (!(eroded >= 0.0) || !std::isfinite(eroded)) throw std::invalid_argument("FootprintConfig.eroded: expected a finite length >= 0");
  if (!(gap > 0.0) || !std::isfinite(gap)) throw std::invalid_argument("FootprintConfig.gap: expected a positive finite length");
  if (!(row_step >= 0.0) || !std::isfinite(row_step)) throw std::invalid_argument("FootprintConfig.row_step: expected a finite angle >= 0");
  if (!eye.allFinite()) throw std::invalid_argument("FootprintConfig.eye: expected finite coordinates");
}

void thin_by_area(const float* z, std::size_t n, std::size_t count, std::vector<std::int64_t>& keep,
                  std::vector<double>& weight) {
  keep.clear();
  weight.clear();
  if (count == 0 || n <= count) {
    for (std::size_t i = 0; i < n; ++i) {
      keep.push_back(static_cast<std::int64_t>(i));
      weight.push_back(1.0);
    }
    return;
  }
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += static_cast<double>(z[i]) * z[i];
  const double step = total / static_cast<double>(count);
  if (!(step > 0.0) || !std::isfinite(step)) {  // no depth to weigh by: every k-th
    const std::size_t k = (n + count - 1) / count;
    for (std::size_t i = 0; i < n; i += k) {
      keep.push_back(static_cast<std::int64_t>(i));
      weight.push_back(static_cast<double>(std::min(k, n - i)));
    }
    return;
  }
  double area = 0.0, last_bin = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double z2 = static_cast<double>(z[i]) * z[i];
    area += z2;
    const double bin = std::floor(area / step);
    if (bin > last_bin) {
      keep.push_back(static_cast<std::int64_t>(i));
      weight.push_back(std::max(1.0, step / std::max(z2, 1e-12)));
      last_bin = bin;
    }
  }
}

int brick_count(double extent, double size, bool cut) {
  if (!std::isfinite(extent) || extent < 0.0) {
    throw std::invalid_argument("extent: expected a finite length >= 0, got " + std::to_string(extent));
  }
  if (!std::isfinite(size) || !(size > 0.0)) {
    throw std::invalid_argument("size: expected a positive finite length, got " + std::to_string(size));
  }
  extent = std::min(extent, 1e6 * size);  // a million bricks: the count stays an int
  if (cut) return std::max(1, static_cast<int>(std::ceil(extent / size - kCutSliver)));
  return std::max(1, static_cast<int>(std::nearbyint(extent / size)));  // round half to even, as Python's round
}

std::vector<FootprintPart> split_footprint(const Rows& points_world, const Rows& normals_world, const Brick& brick,
                                           const std::vector<std::uint8_t>& at_border, const FootprintConfig& config) {
  config.validate();
  const Eigen::Index count = points_world.rows();
  if (normals_world.rows() != count) {
    throw std::invalid_argument("normals_world: expected one normal per point (" + std::to_string(count) + "), got " +
                                std::to_string(normals_world.rows()));
  }
  if (!at_border.empty() && static_cast<Eigen::Index>(at_border.size()) != count) {
    throw std::invalid_argument("at_border: expected one flag per point (" + std::to_string(count) + ") or none, got " +
                                std::to_string(at_border.size()));
  }
  if (!points_world.allFinite()) throw std::invalid_argument("points_world: expected finite coordinates (metres), got a NaN or an infinity");
  if (!normals_world.allFinite()) throw std::invalid_argument("normals_world: expected finite components (zero where none), got a NaN or an infinity");
  brick.validate();
  const double hgt = brick.height;
  std::vector<int> layer(static_cast<std::size_t>(count));
  std::vector<std::uint8_t> top(static_cast<std::size_t>(count)), side(static_cast<std::size_t>(count));
  std::map<int, std::vector<std::int64_t>> by_layer;
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Vector3d nrm = normals_world.row(i).transpose();
    const double nz = std::abs(nrm.z());
    const bool has_normal = nrm.squaredNorm() > 0.25;  // zero: none taken there
    top[i] = nz > 0.8;
    side[i] = nz < 0.3 && has_normal;
    // a top face (and a point without a normal: most often a top face's edge) lies at a
    // multiple of the height less the noise margin; a side face's point belongs to the brick
    // whose height span holds it
    const double margin = (top[i] || !has_normal) ? kLayerMargin : kEdgeMargin;
    const double l = std::floor((points_world(i, 2) - margin) / hgt);
    layer[i] = static_cast<int>(std::clamp(l, 0.0, 50.0));
    by_layer[layer[i]].push_back(i);
  }
  std::vector<FootprintPart> out;
  for (const auto& [lay, in_layer] : by_layer) {
    if (in_layer.size() < 3) continue;
    std::vector<Eigen::Vector2d> layer_xy(in_layer.size());
    for (std::size_t k = 0; k < in_layer.size(); ++k) layer_xy[k] = points_world.row(in_layer[k]).head<2>().transpose();
    for (const auto& members : connected_parts(layer_xy, config.gap)) {
      if (members.size() < 3) continue;
      std::vector<std::int64_t> idx(members.size());
      for (std::size_t k = 0; k < members.size(); ++k) idx[k] = in_layer[static_cast<std::size_t>(members[k])];
      const std::size_t n = idx.size();
      if (lay > 0) {
        // a brick on a layer shows its top at the next multiple of the height, or a vertical
        // face most of that height: not the noise on the layer's own top
        std::vector<double> z(n);
        std::size_t tops = 0;
        for (std::size_t k = 0; k < n; ++k) {
          z[k] = points_world(idx[k], 2);
          tops += top[idx[k]] && std::abs(z[k] - (lay + 1) * hgt) < kLayerMargin;
        }
        const auto [lo_z, hi_z] = trimmed_range(z, 0.05);
        if (tops < std::max<std::size_t>(3, n / 4) && hi_z - lo_z < hgt / 3.0) continue;
      }
      std::vector<std::vector<std::int64_t>> todo{std::move(idx)};
      std::optional<double> yaw90;  // the connected part's, then its cuts'
      while (!todo.empty()) {
        std::vector<std::int64_t> indices = std::move(todo.back());
        todo.pop_back();
        Described d = describe(std::move(indices), lay, points_world, normals_world, side, brick, at_border, config, yaw90);
        yaw90 = d.part.yaw90;
        // a part that is no rectangle (bricks joined at a corner, staggered, an L or a T) is
        // cut where the footprint steps, as long as the parts it leaves do
        std::optional<std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>>> pieces;
        if (config.cut_steps && out.size() + todo.size() + 1 < kMaxParts) pieces = cut_at_step(d, brick, config);
        if (pieces) {
          todo.push_back(std::move(pieces->second));
          todo.push_back(std::move(pieces->first));
        } else {
          out.push_back(std::move(d.part));
        }
      }
    }
  }
  return out;
}

}  // namespace brickfit
