#include <gtest/gtest.h>

#include <random>

#include "brickfit/initialization.hpp"
#include "brickfit/model.hpp"
#include "brickfit/pose.hpp"

using namespace brickfit;

namespace {
Eigen::Isometry3d level_view(double beta, double x = 0.0, double z = 1.0) {
  Pose6 p;
  p << x, 0.3, z, 0.0, beta, 0.0;
  return pose_to_transform(p);
}
}  // namespace

TEST(Model, ViewAngleIsYawPlusBearingForALevelCamera) {
  // Brick straight ahead: the view angle is the yaw alone (up to the sign convention).
  const double a = view_angle(camera_in_brick(level_view(0.3)));
  EXPECT_NEAR(std::abs(a), 0.3, 1e-9);
  // Off to the side by the bearing gamma = atan2(x, z), the same yaw looks different.
  const double gamma = std::atan2(0.5, 1.0);
  const double b = view_angle(camera_in_brick(level_view(0.3, 0.5, 1.0)));
  EXPECT_NEAR(std::abs(b), std::abs(std::abs(a) - gamma), 1e-9);
}

TEST(Model, FaceSelectionFollowsTheSignOfTheViewAngle) {  // eq. (1)
  const Brick brick = Brick::mbzirc("red");
  Cloud cloud;
  const ModelInfo pos = generate_model(brick, level_view(0.4), ModelConfig{}, cloud);
  const ModelInfo neg = generate_model(brick, level_view(-0.4), ModelConfig{}, cloud);
  EXPECT_NE(pos.view_angle > 0, neg.view_angle > 0);
  EXPECT_EQ(pos.faces[2], pos.view_angle > 0 ? 2 : 4);
  EXPECT_EQ(neg.faces[2], neg.view_angle > 0 ? 2 : 4);
  EXPECT_EQ(pos.faces[0], 1);
  EXPECT_EQ(pos.faces[1], 3);
}

TEST(Model, SamplingIntervalsFollowEquationTwo) {
  const Brick brick = Brick::mbzirc("red");
  Cloud cloud;
  ModelConfig cfg;
  cfg.base_interval = 0.03;
  const ModelInfo front = generate_model(brick, level_view(0.0), cfg, cloud);
  EXPECT_NEAR(front.intervals[0], 0.03 / 3.0, 1e-12);  // face 1: st / (3 - 0)
  EXPECT_NEAR(front.intervals[1], 0.03, 1e-12);        // face 3: st
  EXPECT_NEAR(front.intervals[2], 0.03, 1e-12);        // face 2/4: st / (1 + 0)
  const ModelInfo diag = generate_model(brick, level_view(M_PI / 4), cfg, cloud);
  EXPECT_NEAR(diag.intervals[0], 0.03 / 2.0, 1e-9);  // st / (3 - 1)
  EXPECT_NEAR(diag.intervals[2], 0.03 / 2.0, 1e-9);  // st / (1 + 1)
}

TEST(Model, PointsLieOnTheThreeFacesSeenByTheCamera) {
  const Brick brick = Brick::mbzirc("red");
  Cloud cloud;
  const Eigen::Isometry3d T = level_view(0.5);
  generate_model(brick, T, ModelConfig{}, cloud);
  ASSERT_GT(cloud.size(), 100u);
  const Eigen::Vector3d cam = camera_in_brick(T);
  for (const auto& p : cloud) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    const bool on_side = std::abs(std::abs(q.y()) - brick.width / 2) < 1e-6 && q.y() * cam.y() > 0;
    const bool on_top = std::abs(std::abs(q.z()) - brick.height / 2) < 1e-6 && q.z() * cam.z() > 0;
    const bool on_end = std::abs(std::abs(q.x()) - brick.length / 2) < 1e-6 && q.x() * cam.x() > 0;
    EXPECT_TRUE(on_side || on_top || on_end);
    EXPECT_LE(std::abs(q.x()), brick.length / 2 + 1e-6);
  }
}

TEST(Model, LongBricksRespectThePointBudget) {
  Cloud cloud;
  ModelConfig cfg;
  cfg.max_points = 2000;
  const ModelInfo info = generate_model(Brick::mbzirc("orange"), level_view(0.0, 0.0, 3.0), cfg, cloud);
  EXPECT_LE(info.points, 2000);
  EXPECT_GT(info.points, 500);
}

TEST(Model, FaceGridNearestPointIsTheBruteForceNearestPoint) {
  const Brick brick = Brick::mbzirc("red");
  Cloud cloud;
  const ModelInfo info = generate_model(brick, level_view(0.6), ModelConfig{}, cloud);
  ASSERT_EQ(info.grid_count, 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.25f, 0.25f);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng));
    float d2 = 0.0f;
    const int i = nearest_model_point(info, q, d2);
    float best = std::numeric_limits<float>::infinity();
    for (const auto& p : cloud) best = std::min(best, (p.getVector3fMap() - q).squaredNorm());
    ASSERT_GE(i, 0);
    EXPECT_NEAR(d2, best, 1e-7f);  // ties on shared edges may pick another index
    EXPECT_NEAR((cloud[i].getVector3fMap() - q).squaredNorm(), d2, 1e-7f);
  }
}
