// The multi-target tracker (multi_target.hpp): its Hungarian method against brute force, the
// gate's distance, the boxes' overlap, and tracks born, coasting and coming back with their ids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "brickfit/multi_target.hpp"

using namespace brickfit;

namespace {

const Eigen::Vector3d kRed(0.30, 0.20, 0.20);

Eigen::Isometry3d planar(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

// A whole brick seen well: 3 mm and 0.5 degrees.
TargetDetection seen(int colour, double x, double y, double yaw = 0.0) {
  TargetDetection d;
  d.colour = colour;
  d.T_world_brick = planar(x, y, 0.1, yaw);
  d.covariance = Matrix6d::Zero();
  d.covariance.diagonal() << 9e-6, 9e-6, 9e-6, 1e-4, 1e-4, std::pow(0.5 * M_PI / 180, 2);
  d.constrained = true;
  return d;
}

// Most pairs, then least cost, over every permutation.
std::pair<int, double> brute_force(const std::vector<double>& c, int n, int m) {
  std::vector<int> cols(static_cast<std::size_t>(std::max(n, m)));
  std::iota(cols.begin(), cols.end(), 0);
  std::pair<int, double> best{0, 0.0};
  do {
    int pairs = 0;
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      const int j = cols[static_cast<std::size_t>(i)];
      if (j < m && c[static_cast<std::size_t>(i * m + j)] < kInfeasible) {
        ++pairs;
        total += c[static_cast<std::size_t>(i * m + j)];
      }
    }
    if (pairs > best.first || (pairs == best.first && total < best.second)) best = {pairs, total};
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

}  // namespace

TEST(MultiTarget, TheAssignmentIsTheCheapestOneWithTheMostPairs) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (const auto& [n, m] : std::vector<std::pair<int, int>>{{3, 3}, {2, 5}, {5, 2}, {4, 4}, {1, 3}}) {
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<double> c(static_cast<std::size_t>(n * m));
      for (auto& v : c) v = uni(rng) < 0.3 ? kInfeasible : 10.0 * uni(rng);
      const auto pairs = linear_sum_assignment(c, n, m);
      std::vector<int> rows, cols;
      double total = 0.0;
      for (const auto& [i, j] : pairs) {
        ASSERT_LT(c[static_cast<std::size_t>(i * m + j)], kInfeasible);
        rows.push_back(i);
        cols.push_back(j);
        total += c[static_cast<std::size_t>(i * m + j)];
      }
      EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
      std::sort(cols.begin(), cols.end());
      EXPECT_EQ(std::adjacent_find(cols.begin(), cols.end()), cols.end());  // each column once
      EXPECT_EQ(std::adjacent_find(rows.begin(), rows.end()), rows.end());  // each row once
      const auto best = brute_force(c, n, m);
      EXPECT_EQ(static_cast<int>(pairs.size()), best.first);
      EXPECT_NEAR(total, best.second, 1e-9);
    }
  }
  EXPECT_TRUE(linear_sum_assignment({}, 0, 3).empty());
  EXPECT_THROW(linear_sum_assignment({NAN, 1.0}, 1, 2), std::invalid_argument);
  EXPECT_THROW(linear_sum_assignment({1.0}, 1, 2), std::invalid_argument);
  // costs whose differences overflow: an error, not an endless loop
  EXPECT_THROW(linear_sum_assignment({-1.7e308, 1.7e308, 1.7e308, -1.7e308}, 2, 2), std::invalid_argument);
}

TEST(MultiTarget, TheGatesDistanceIsExactAndRefusesABrokenCovariance) {
  Eigen::Matrix3d A;
  A << 0.3, -1.2, 0.5, 0.8, 0.1, -0.4, 1.1, 0.7, 0.9;
  const Eigen::Matrix3d S = A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d r(0.4, -1.3, 0.2);
  EXPECT_NEAR(mahalanobis3(S, r), r.dot(S.ldlt().solve(r)), 1e-12 * r.dot(S.ldlt().solve(r)));
  Eigen::Matrix3d indefinite;
  indefinite << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  EXPECT_TRUE(std::isinf(mahalanobis3(indefinite, r)));
  EXPECT_TRUE(std::isinf(mahalanobis3(Eigen::Matrix3d::Constant(NAN), r)));
}

TEST(MultiTarget, BoxesOfOneBrickOverlapTouchingNeighboursDoNot) {
  const Eigen::Isometry3d a = planar(2.0, 0.0, 0.1, 0.3);
  EXPECT_TRUE(boxes_overlap(a, a, kRed));
  EXPECT_TRUE(boxes_overlap(a, a * planar(0.05, 0.03, 0.0, 0.1), kRed));
  EXPECT_FALSE(boxes_overlap(a, a * planar(0.0, 0.201, 0.0, 0.0), kRed));   // side by side
  EXPECT_FALSE(boxes_overlap(a, a * planar(0.301, 0.0, 0.0, 0.0), kRed));   // end to end
  EXPECT_FALSE(boxes_overlap(a, a * planar(0.0, 0.0, 0.2, 0.0), kRed));     // stacked
  // 0.15 m along the length: half the footprint overlaps, over 0.25 and not over 0.5
  EXPECT_TRUE(boxes_overlap(a, a * planar(0.14, 0.0, 0.0, 0.0), kRed, 0.25));
  EXPECT_FALSE(boxes_overlap(a, a * planar(0.16, 0.0, 0.0, 0.0), kRed, 0.5));
}

TEST(MultiTarget, ATrackIsBornAfterThreeFramesCoastsAndComesBackWithItsId) {
  MultiTargetConfig cfg;
  MultiTargetTracker t({kRed, kRed}, cfg);
  const Eigen::Isometry3d T_world_camera = planar(0.0, 0.0, 0.9, 0.0);
  double stamp = 0.0;
  auto frame = [&](const std::vector<TargetDetection>& ds) {
    t.predict(1.0 / 30);
    stamp += 1.0 / 30;
    t.associate(ds, stamp);
    return t.report(T_world_camera);
  };
  EXPECT_TRUE(frame({seen(0, 2.0, 0.0)}).empty());  // tentative
  EXPECT_TRUE(frame({seen(0, 2.0, 0.0)}).empty());
  auto tracks = frame({seen(0, 2.0, 0.0), seen(1, 2.0, 0.0)});  // another colour at the same place: its own
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, 0);
  EXPECT_EQ(tracks[0].status, TargetStatus::kNew);
  EXPECT_TRUE(tracks[0].valid);
  EXPECT_NEAR((tracks[0].T_world_brick.translation() - Eigen::Vector3d(2.0, 0.0, 0.1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((tracks[0].T_camera_brick.translation() - Eigen::Vector3d(2.0, 0.0, -0.8)).norm(), 0.0, 1e-9);
  EXPECT_EQ(t.prior_yaws()[0].size(), 1u);
  for (int k = 0; k < 2; ++k) tracks = frame({seen(0, 2.0, 0.0), seen(1, 2.0, 0.0)});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[1].id, 1);
  EXPECT_EQ(tracks[1].colour, 1);
  // hidden for a second: coasting, not valid, the same id
  for (int k = 0; k < 30; ++k) tracks = frame({seen(1, 2.0, 0.0)});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].status, TargetStatus::kCoasting);
  EXPECT_FALSE(tracks[0].valid);
  EXPECT_EQ(tracks[0].detection, -1);
  // back 1 cm off its prediction: the same id, tracked
  tracks = frame({seen(0, 2.01, 0.0, 0.01), seen(1, 2.0, 0.0)});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].id, 0);
  EXPECT_EQ(tracks[0].status, TargetStatus::kTracked);
  EXPECT_TRUE(tracks[0].valid);
  EXPECT_EQ(tracks[0].detection, 0);
  // unseen longer than coast_s: dropped; a brick there later is a new one
  for (int k = 0; k < 70; ++k) tracks = frame({seen(1, 2.0, 0.0)});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, 1);
  for (int k = 0; k < 3; ++k) tracks = frame({seen(0, 2.0, 0.0), seen(1, 2.0, 0.0)});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[1].id, 2);
  t.reset();
  EXPECT_EQ(t.size(), 0u);
}

TEST(MultiTarget, ABrickMovedFarIsAnOutlierUntilItRestarts) {
  MultiTargetConfig cfg;
  MultiTargetTracker t({kRed}, cfg);
  const Eigen::Isometry3d T_world_camera = planar(0.0, 0.0, 0.9, 0.0);
  double stamp = 0.0;
  std::vector<TargetTrack> tracks;
  auto frame = [&](const TargetDetection& d) {
    t.predict(1.0 / 30);
    stamp += 1.0 / 30;
    t.associate({d}, stamp);
    tracks = t.report(T_world_camera);
  };
  for (int k = 0; k < 10; ++k) frame(seen(0, 2.0, 0.0));
  ASSERT_EQ(tracks.size(), 1u);
  // 4 cm along: within the gate (its 2 cm floor), beyond the matching step's 4 sigma of 3 mm
  for (int k = 1; k < cfg.reinit_after; ++k) {
    frame(seen(0, 2.04, 0.0));
    ASSERT_EQ(tracks.size(), 1u);
    EXPECT_FALSE(tracks[0].valid) << k;  // seen, kept, not trusted
    EXPECT_NEAR(tracks[0].T_world_brick.translation().x(), 2.0, 1e-3);
  }
  frame(seen(0, 2.04, 0.0));  // the reinit_after-th: restarted there, the same id
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, 0);
  EXPECT_NEAR(tracks[0].T_world_brick.translation().x(), 2.04, 1e-9);
  EXPECT_THROW(t.associate({seen(3, 2.0, 0.0)}, stamp), std::invalid_argument);  // no such colour
  EXPECT_THROW(MultiTargetTracker({}, cfg), std::invalid_argument);
  MultiTargetConfig bad;
  bad.gate = -1.0;
  EXPECT_THROW(MultiTargetTracker({kRed}, bad), std::invalid_argument);
}
