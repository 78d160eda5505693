// The split of one colour's points into bricks' parts (footprint.hpp), on synthetic top faces
// and sides of bricks whose layout is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "brickfit/footprint.hpp"

using namespace brickfit;

namespace {
using Rows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Cloud {
  std::vector<Eigen::Vector3d> points, normals;
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    points.push_back(p);
    normals.push_back(n);
  }
  // A brick's top face sampled on a 1 cm grid, the brick's length along world x turned by yaw.
  void top(const Brick& b, double x, double y, int layer, double yaw = 0.0) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (double u = -b.length / 2 + 0.005; u < b.length / 2; u += 0.01) {
      for (double v = -b.width / 2 + 0.005; v < b.width / 2; v += 0.01) {
        add({x + c * u - s * v, y + s * u + c * v, (layer + 1) * b.height}, {0, 0, 1});
      }
    }
  }
  // Its four vertical faces sampled on a 2 cm grid, with their normals (their directions fix
  // the part's yaw, as a camera's view of the faces does).
  void sides(const Brick& b, double x, double y, int layer, double yaw = 0.0) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (double z = layer * b.height + 0.01; z < (layer + 1) * b.height; z += 0.02) {
      for (double u = -b.length / 2 + 0.01; u < b.length / 2; u += 0.02) {
        for (const double v : {-b.width / 2, b.width / 2}) {
          add({x + c * u - s * v, y + s * u + c * v, z}, {-s * (v > 0 ? 1 : -1), c * (v > 0 ? 1 : -1), 0});
        }
      }
      for (double v = -b.width / 2 + 0.01; v < b.width / 2; v += 0.02) {
        for (const double u : {-b.length / 2, b.length / 2}) {
          add({x + c * u - s * v, y + s * u + c * v, z}, {c * (u > 0 ? 1 : -1), s * (u > 0 ? 1 : -1), 0});
        }
      }
    }
  }
  void brick(const Brick& b, double x, double y, int layer, double yaw = 0.0) {
    top(b, x, y, layer, yaw);
    sides(b, x, y, layer, yaw);
  }
  Rows P() const { return rows(points); }
  Rows N() const { return rows(normals); }
  static Rows rows(const std::vector<Eigen::Vector3d>& v) {
    Rows r(static_cast<Eigen::Index>(v.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) r.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
    return r;
  }
};

const Brick kRed = Brick::mbzirc("red");  // 0.30 x 0.20 x 0.20 m
}  // namespace

TEST(Footprint, BrickCountRoundsHalfToEvenAndCountsEveryBrickACutSideShows) {
  EXPECT_EQ(brick_count(0.5, 0.2, false), 2);   // 2.5: to even, as Python's round
  EXPECT_EQ(brick_count(0.61, 0.2, false), 3);
  EXPECT_EQ(brick_count(0.05, 0.2, false), 1);  // never none
  EXPECT_EQ(brick_count(0.496, 0.2, true), 3);  // 2.48 bricks shown, cut: the third is there
  EXPECT_EQ(brick_count(0.41, 0.2, true), 2);   // a 1 cm sliver at the border is not counted
}

TEST(Footprint, TheTrimmedRangeRefusesNoValuesAndAShareOverHalf) {
  EXPECT_EQ(trimmed_range({3.0, 1.0, 2.0}, 0.005), std::make_pair(1.0, 3.0));
  EXPECT_THROW(trimmed_range({}, 0.005), std::invalid_argument);
  EXPECT_THROW(trimmed_range({1.0, 2.0}, 0.5), std::invalid_argument);
}

TEST(Footprint, BricksApartAreTwoPartsEachOneBrick) {
  Cloud c;
  c.top(kRed, 2.0, 0.0, 0);
  c.top(kRed, 2.0, 0.5, 0);  // 30 cm apart
  const auto parts = split_footprint(c.P(), c.N(), kRed, {}, FootprintConfig{});
  ASSERT_EQ(parts.size(), 2u);
  for (const auto& p : parts) {
    EXPECT_EQ(p.layer, 0);
    EXPECT_EQ(p.m * p.n, 1);
    EXPECT_FALSE(p.ambiguous);
    // the length (0.30) along u1 or u2, whichever the rectangle's angle made first
    const double e_long = p.long_u1 ? p.extent.x() : p.extent.y();
    EXPECT_NEAR(e_long, 0.29, 0.011);
  }
  EXPECT_EQ(parts[0].indices.size() + parts[1].indices.size(), c.points.size());
}

TEST(Footprint, ARowOfThreeTouchingIsOnePartTiledThreeAcross) {
  Cloud c;
  const double yaw = 0.2;  // side by side along the bricks' own y
  for (int k = 0; k < 3; ++k) c.top(kRed, 2.0 - std::sin(yaw) * k * 0.201, std::cos(yaw) * k * 0.201, 0, yaw);
  FootprintConfig config;
  config.eroded = 0.01;  // the 1 cm grid's samples stop 5 mm short of each edge
  const auto parts = split_footprint(c.P(), c.N(), kRed, {}, config);
  ASSERT_EQ(parts.size(), 1u);
  const auto& p = parts[0];
  EXPECT_EQ(p.m, 1);
  EXPECT_EQ(p.n, 3);
  EXPECT_FALSE(p.ambiguous);
  const double e_across = p.long_u1 ? p.extent.y() : p.extent.x();
  EXPECT_NEAR(e_across, 0.602, 0.01);
}

TEST(Footprint, ABrickOnAnotherIsTheNextLayerAndNoiseOnATopIsNot) {
  Cloud c;
  c.top(kRed, 2.0, 0.0, 0);
  c.top(kRed, 2.0, 0.0, 1);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.004);
  // edge samples of a layer-0 top (no normal taken), 3 cm high with noise: above the first
  // layer's top, but neither a top at 0.4 m nor a vertical face: not a brick on the layer
  for (int k = 0; k < 200; ++k) c.add({2.4 + 0.001 * k, 0.6, 0.23 + noise(rng)}, {0, 0, 0});
  const auto parts = split_footprint(c.P(), c.N(), kRed, {}, FootprintConfig{});
  int layer0 = 0, layer1 = 0;
  for (const auto& p : parts) (p.layer == 0 ? layer0 : layer1) += 1;
  EXPECT_EQ(layer1, 1);  // the stacked brick, not the lifted noise
  EXPECT_GE(layer0, 1);
}

TEST(Footprint, APointWithoutANormalNearATopTakesTheTopsMargin) {
  // a top face's edge samples have no normal; 1 cm over the top (noise) they stay on its
  // layer (a side face's point 1 cm over a layer's top would belong to the next one)
  Cloud c;
  c.top(kRed, 2.0, 0.0, 0);
  const std::size_t on_top = c.points.size();
  for (int k = 0; k < 30; ++k) c.add({1.9 + 0.005 * k, 0.095, 0.21}, {0, 0, 0});  // its +y edge, lifted 1 cm
  const auto parts = split_footprint(c.P(), c.N(), kRed, {}, FootprintConfig{});
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].layer, 0);
  EXPECT_EQ(parts[0].indices.size(), on_top + 30);
}

TEST(Footprint, ASideAtTheImageBorderIsCut) {
  Cloud c;
  for (int k = 0; k < 3; ++k) c.top(kRed, 2.0, k * 0.201, 0);
  std::vector<std::uint8_t> border(c.points.size(), 0);
  for (std::size_t i = 0; i < c.points.size(); ++i) border[i] = c.points[i].y() > 0.49;  // the +y end at the border
  const auto parts = split_footprint(c.P(), c.N(), kRed, border, FootprintConfig{});
  ASSERT_EQ(parts.size(), 1u);
  const auto& cut = parts[0].cut;
  EXPECT_EQ(cut[0] || cut[1] || cut[2] || cut[3], true);
  EXPECT_EQ(int(cut[0]) + int(cut[1]) + int(cut[2]) + int(cut[3]), 1);  // that end only
}

namespace {
// Two bricks touching: the second at (dx, dy) from the first in the first's frame, turned by
// dyaw; the pair turned by yaw about the first's centre at (2, 0).
struct Joined {
  const char* name;
  double dx, dy, dyaw;
};
class JoinedBricks : public ::testing::TestWithParam<std::tuple<Joined, double>> {};

// The points of a brick's cloud that lie off the other brick's box (by 3 mm; the faces where
// they touch are hidden), and of its vertical faces those that face the eye at (0, 0, 1).
void add_seen(Cloud& into, const Cloud& brick, const Eigen::Vector3d& other, double other_yaw) {
  const double c = std::cos(other_yaw), s = std::sin(other_yaw);
  for (std::size_t i = 0; i < brick.points.size(); ++i) {
    const Eigen::Vector3d& p = brick.points[i];
    const Eigen::Vector3d& nrm = brick.normals[i];
    const Eigen::Vector3d r = p - other;
    const double u = c * r.x() + s * r.y(), v = -s * r.x() + c * r.y();
    if (std::abs(u) < kRed.length / 2 + 0.003 && std::abs(v) < kRed.width / 2 + 0.003) continue;
    if (nrm.z() == 0.0 && nrm.dot(Eigen::Vector3d(0, 0, 1) - p) <= 0.0) continue;
    into.add(p, nrm);
  }
}
}  // namespace

TEST_P(JoinedBricks, AreCutIntoTheirTwoBricksWhereTheFootprintSteps) {
  const auto [j, yaw] = GetParam();
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d a(2.0, 0.0, 0.1), b(2.0 + c * j.dx - s * j.dy, s * j.dx + c * j.dy, 0.1);
  Cloud brick_a, brick_b, cloud;
  brick_a.brick(kRed, a.x(), a.y(), 0, yaw);
  brick_b.brick(kRed, b.x(), b.y(), 0, yaw + j.dyaw);
  add_seen(cloud, brick_a, b, yaw + j.dyaw);
  const std::size_t first = cloud.points.size();
  add_seen(cloud, brick_b, a, yaw);
  FootprintConfig config;
  config.eroded = 0.01;  // the 1 cm grid's samples stop 5 mm short of each edge
  const auto parts = split_footprint(cloud.P(), cloud.N(), kRed, {}, config);
  ASSERT_EQ(parts.size(), 2u) << j.name;
  for (const auto& p : parts) {
    EXPECT_EQ(p.m * p.n, 1) << j.name;
    const double e_long = p.long_u1 ? p.extent.x() : p.extent.y(), e_across = p.long_u1 ? p.extent.y() : p.extent.x();
    EXPECT_NEAR(e_long, kRed.length, 0.015) << j.name;
    EXPECT_NEAR(e_across, kRed.width, 0.015) << j.name;
    // each part one brick's points (its faces at the cut may go either way: 5 % of them)
    std::size_t of_first = 0;
    for (const auto i : p.indices) of_first += i < static_cast<std::int64_t>(first);
    const double share = static_cast<double>(of_first) / static_cast<double>(p.indices.size());
    EXPECT_TRUE(share > 0.95 || share < 0.05) << j.name << ": " << share;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Footprint, JoinedBricks,
    ::testing::Combine(::testing::Values(Joined{"staggered by half a length", 0.15, 0.201, 0.0},
                                         Joined{"staggered by two thirds", 0.2, 0.201, 0.0},
                                         Joined{"corner to corner", 0.301, 0.201, 0.0},
                                         Joined{"end to end, offset half a width", 0.301, 0.1, 0.0},
                                         Joined{"an L", 0.251, 0.05, M_PI / 2}, Joined{"a T", 0.0, 0.251, M_PI / 2}),
                       ::testing::Values(0.0, 0.5, 1.2)));

// The points of `c` outside the box [x0, x1] x [y0, y1] on the ground (an occluder hid them).
Cloud without(const Cloud& c, double x0, double x1, double y0, double y1) {
  Cloud out;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3d& p = c.points[i];
    if (!(p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1)) out.add(p, c.normals[i]);
  }
  return out;
}

TEST(Footprint, ABrickWithABiteOutOfItARowOfTwoOrARowHalfHiddenIsNotCut) {
  Cloud whole, row;
  whole.brick(kRed, 2.0, 0.0, 0);
  row.brick(kRed, 2.0, 0.0, 0);
  row.brick(kRed, 2.0, 0.201, 0);  // side by side along y: 0.30 x 0.40
  const Cloud bitten = without(whole, 2.03, 9.0, 0.02, 9.0);  // a corner, 0.12 x 0.08 m: too small to cut
  // half of the second brick hidden (0.15 x 0.20 m): the row fills 75 % of its rectangle, and
  // a cut between the bricks leaves a half brick, one across leaves two halves: neither is
  // whole bricks on both sides
  const Cloud half_hidden = without(row, 2.0, 9.0, 0.1005, 9.0);
  FootprintConfig config;
  config.eroded = 0.01;
  for (const Cloud* c : {&bitten, static_cast<const Cloud*>(&row), &half_hidden}) {
    const auto parts = split_footprint(c->P(), c->N(), kRed, {}, config);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].indices.size(), c->points.size());
  }
}

TEST(Footprint, AJoinedPairIsNotCutFarOffAtTheImagesBorderOrWithCutStepsOff) {
  // staggered by half a length (cut into its two bricks in JoinedBricks)
  Cloud pair;
  pair.brick(kRed, 2.0, 0.0, 0);
  pair.brick(kRed, 2.15, 0.201, 0);
  FootprintConfig config;
  config.eroded = 0.01;
  ASSERT_EQ(split_footprint(pair.P(), pair.N(), kRed, {}, config).size(), 2u);
  FootprintConfig off = config;
  off.cut_steps = false;
  EXPECT_EQ(split_footprint(pair.P(), pair.N(), kRed, {}, off).size(), 1u);
  // seen from 4 m away, 0.9 m up, on a 2-pixel grid at f = 525 px: rows 9 cm apart on the top
  FootprintConfig far = config;
  far.eye = Eigen::Vector3d(-2.0, 0.0, 0.9);
  far.row_step = 2.0 / 525.0;
  EXPECT_EQ(split_footprint(pair.P(), pair.N(), kRed, {}, far).size(), 1u);
  FootprintConfig near = far;
  near.eye = Eigen::Vector3d(1.0, 0.1, 0.9);  // 1 m away: cut
  EXPECT_EQ(split_footprint(pair.P(), pair.N(), kRed, {}, near).size(), 2u);
  // its +y end at the image's border
  std::vector<std::uint8_t> border(pair.points.size(), 0);
  for (std::size_t i = 0; i < pair.points.size(); ++i) border[i] = pair.points[i].y() > 0.29;
  EXPECT_EQ(split_footprint(pair.P(), pair.N(), kRed, border, config).size(), 1u);
}

namespace {
// The message of the std::invalid_argument that f throws ("" if none).
template <typename F>
std::string thrown(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Footprint, BadInputNamesTheArgument) {
  Cloud c;
  c.top(kRed, 2.0, 0.0, 0);
  FootprintConfig bad;
  bad.gap = -1.0;
  EXPECT_NE(thrown([&] { split_footprint(c.P(), c.N(), kRed, {}, bad); }).find("gap"), std::string::npos);
  const std::vector<std::uint8_t> short_border(3, 0);
  EXPECT_NE(thrown([&] { split_footprint(c.P(), c.N(), kRed, short_border, FootprintConfig{}); }).find("at_border"),
            std::string::npos);
  EXPECT_NE(thrown([&] { split_footprint(c.P(), c.N().topRows(2), kRed, {}, FootprintConfig{}); }).find("normals_world"),
            std::string::npos);
  Rows nan = c.P();
  nan(3, 0) = std::nan("");
  EXPECT_NE(thrown([&] { split_footprint(nan, c.N(), kRed, {}, FootprintConfig{}); }).find("points_world"),
            std::string::npos);
  EXPECT_NE(thrown([] { brick_count(std::nan(""), 0.2, false); }).find("extent"), std::string::npos);
  EXPECT_NE(thrown([] { brick_count(0.5, 0.0, false); }).find("size"), std::string::npos);
}

TEST(Footprint, AHugeOrFarApartFootprintIsOnePartNotACrash) {
  Cloud c;
  c.top(kRed, 2.0, 0.0, 0);
  c.top(kRed, 1e9, 0.0, 0);  // a billion metres away: no raster is drawn for it, nor is it cut
  const auto parts = split_footprint(c.P(), c.N(), kRed, {}, FootprintConfig{});
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].indices.size(), c.points.size());
}

TEST(Footprint, ThinningByAreaKeepsNearAndFarAlikePerSquareMetreAndCountsThemUnbiased) {
  // rows of 40 samples at 1 m then 15 at 3 m (a near brick, a far one behind it), 60 rows
  std::vector<float> z;
  for (int row = 0; row < 60; ++row) {
    for (int k = 0; k < 40; ++k) z.push_back(1.0f);
    for (int k = 0; k < 15; ++k) z.push_back(3.0f);
  }
  std::vector<std::int64_t> keep;
  std::vector<double> weight;
  thin_by_area(z.data(), z.size(), 800, keep, weight);
  EXPECT_NEAR(static_cast<double>(keep.size()), 800.0, 10.0);
  double near = 0.0, far = 0.0;
  std::size_t kept_far = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (z[static_cast<std::size_t>(keep[i])] < 2.0f) {
      near += weight[i];
    } else {
      far += weight[i];
      ++kept_far;
    }
  }
  EXPECT_NEAR(near, 2400.0, 0.02 * 2400.0);  // each kept sample counts for those it stands for
  EXPECT_NEAR(far, 900.0, 0.02 * 900.0);
  EXPECT_GT(kept_far, 400u);  // the far brick, 27 % of the samples, keeps most of the budget (its area)
  thin_by_area(z.data(), 100, 800, keep, weight);  // no more than the budget: all, weight 1
  ASSERT_EQ(keep.size(), 100u);
  EXPECT_EQ(weight[0], 1.0);
}
