// The parts' fits (part_fit.hpp) on rendered bricks whose poses are known: the split's parts of
// two touching bricks fitted as two bricks near the truth, and the face-support rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "brickfit/footprint.hpp"
#include "brickfit/part_fit.hpp"
#include "brickfit/testing/synthetic.hpp"

using namespace brickfit;

namespace {
using Rows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

const Brick kRed = Brick::mbzirc("red");

// Every second pixel's point on the nearest of the bricks (no noise; not the ground), with its face's normal,
// as the detector holds one colour's points.
struct Scene {
  std::vector<float> camera;
  std::vector<Eigen::Vector3d> world, normals;

  Scene(const CameraIntrinsics& cam, const Eigen::Isometry3d& T_world_camera, const std::vector<Eigen::Isometry3d>& bricks) {
    std::vector<test::Frame> frames;
    for (const auto& T : bricks) frames.push_back(test::render(cam, kRed, T_world_camera, T));
    const Eigen::Vector3d half(kRed.length / 2, kRed.width / 2, kRed.height / 2);
    for (int v = 0; v < cam.height; v += 2) {
      for (int u = 0; u < cam.width; u += 2) {
        float z = std::numeric_limits<float>::infinity();
        std::size_t which = 0;
        for (std::size_t k = 0; k < frames.size(); ++k) {
          const float d = frames[k].depth.at<float>(v, u);
          if (std::isfinite(d) && d < z) {
            z = d;
            which = k;
          }
        }
        if (!std::isfinite(z)) continue;
        const Eigen::Vector3f p = cam.back_project(static_cast<float>(u), static_cast<float>(v), z);
        const Eigen::Vector3d w = T_world_camera * p.cast<double>();
        // the face it lies on: the box-frame axis where it is nearest the surface
        const Eigen::Vector3d b = bricks[which].inverse() * w;
        if (((b.cwiseAbs() - half).array() > 1e-3).any()) continue;  // the ground (the renderer draws it)
        int axis = 0;
        for (int i = 1; i < 3; ++i) {
          if (half[i] - std::abs(b[i]) < half[axis] - std::abs(b[axis])) axis = i;
        }
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = b[axis] > 0 ? 1.0 : -1.0;
        camera.insert(camera.end(), {p.x(), p.y(), p.z()});
        world.push_back(w);
        normals.push_back(bricks[which].linear() * n);
      }
    }
  }
  ColourPoints points() const {
    ColourPoints c;
    c.points_camera = camera.data();
    c.count = world.size();
    weights.assign(world.size(), 1.0);
    c.weights = weights.data();
    c.world = rows(world);
    c.normals = rows(normals);
    for (std::size_t k = 0; k < world.size(); ++k) c.inner.push_back(static_cast<std::int64_t>(k));
    return c;
  }
  static Rows rows(const std::vector<Eigen::Vector3d>& v) {
    Rows r(static_cast<Eigen::Index>(v.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) r.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
    return r;
  }
  mutable std::vector<double> weights;
};

double yaw_error_mod_pi(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double d = std::atan2(a.linear()(1, 0), a.linear()(0, 0)) - std::atan2(b.linear()(1, 0), b.linear()(0, 0));
  return std::abs(std::remainder(d, M_PI));
}
}  // namespace

TEST(PartFit, TwoTouchingBricksAreTwoBricksNearTheTruth) {
  const CameraIntrinsics cam;
  const Eigen::Isometry3d T_world_camera = test::camera_looking_at({0.3, 0.9, 0.9}, {2.0, 0.0, 0.1});
  // side by side, touching along their lengths (the stockpile's rows)
  const std::vector<Eigen::Isometry3d> truth{test::brick_on_ground(kRed, 2.0, -0.1005, 0.0),
                                             test::brick_on_ground(kRed, 2.0, 0.1005, 0.0)};
  const Scene scene(cam, T_world_camera, truth);
  const ColourPoints pts = scene.points();
  FootprintConfig split;
  split.eroded = 2.0 * 2 * 2.2 / cam.fx;  // two grid steps at the bricks' range
  split.gap = 0.05;
  const auto parts = split_footprint(pts.world, pts.normals, kRed, {}, split);
  ASSERT_EQ(parts.size(), 1u);  // the colour joins them
  PartFitConfig cfg;
  const auto found = fit_part(parts[0], pts, kRed, cam, T_world_camera, std::nullopt, false, cfg);
  ASSERT_EQ(found.size(), 2u);
  for (const auto& T : truth) {
    double best = 1e9;
    const PartDetection* match = nullptr;
    for (const auto& d : found) {
      const double e = (d.T_world_brick.translation() - T.translation()).norm();
      if (e < best) {
        best = e;
        match = &d;
      }
    }
    EXPECT_LT(best, 0.01);
    EXPECT_LT(yaw_error_mod_pi(match->T_world_brick, T), 2.0 * M_PI / 180);
    EXPECT_NEAR((match->T_camera_brick.inverse() * T_world_camera.inverse() * match->T_world_brick).translation().norm(), 0.0, 1e-9);
    EXPECT_GT(match->visible_fraction, 0.3);
    EXPECT_NEAR(match->in_image_fraction, 1.0, 1e-9);
    EXPECT_TRUE(match->covariance.allFinite());
  }
  EXPECT_NE((found[0].T_world_brick.translation() - found[1].T_world_brick.translation()).norm(), 0.0);
  // bad indices are named
  FootprintPart broken = parts[0];
  broken.indices.push_back(static_cast<std::int64_t>(pts.world.rows()));
  EXPECT_THROW(fit_part(broken, pts, kRed, cam, T_world_camera, std::nullopt, false, cfg), std::invalid_argument);
  // a part of kilometres is an error, not an allocation of its tiles
  FootprintPart huge = parts[0];
  huge.m = 20000;
  huge.n = 20000;
  EXPECT_THROW(fit_part(huge, pts, kRed, cam, T_world_camera, std::nullopt, false, cfg), std::invalid_argument);
}

TEST(PartFit, AFaceCountsOnlyWhenSeenOnTheCamerasSide) {
  const Eigen::Isometry3d T = test::brick_on_ground(kRed, 2.0, 0.0, 0.3);
  const Eigen::Vector3d eye(0.0, 1.0, 0.9);  // on the box's +y side (and -x)
  std::vector<Eigen::Vector3d> P, N;
  auto face = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& n, int count) {
    for (int k = 0; k < count; ++k) {
      const double s = (k + 0.5) / count;
      const Eigen::Vector3d p = lo + s * (hi - lo);
      P.push_back(T * p);
      N.push_back(T.linear() * n);
    }
  };
  face({-0.13, -0.08, 0.1}, {0.13, 0.08, 0.1}, {0, 0, 1}, 200);  // the top
  auto support = [&] {
    std::vector<std::int64_t> rows(P.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = static_cast<std::int64_t>(k);
    return face_support(T, {0.3, 0.2, 0.2}, Scene::rows(P), Scene::rows(N), rows, eye);
  };
  EXPECT_EQ(support(), (std::array<bool, 2>{false, false}));
  face({-0.13, -0.1, -0.09}, {0.13, -0.1, 0.06}, {0, -1, 0}, 40);  // the far side (-y): not counted
  EXPECT_EQ(support(), (std::array<bool, 2>{false, false}));
  face({-0.13, 0.1, -0.09}, {0.13, 0.1, 0.06}, {0, 1, 0}, 40);  // the near side (+y)
  EXPECT_EQ(support(), (std::array<bool, 2>{false, true}));
  face({-0.15, -0.08, -0.09}, {-0.15, 0.08, 0.06}, {-1, 0, 0}, 40);  // the near end (-x)
  EXPECT_EQ(support(), (std::array<bool, 2>{true, true}));
}
