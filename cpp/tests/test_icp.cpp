#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "brickfit/icp.hpp"
#include "brickfit/model.hpp"
#include "brickfit/pose.hpp"

using namespace brickfit;

namespace {
// Dense, noisy samples of the faces the camera sees, in the camera frame.
Cloud::Ptr scene_of(const Brick& brick, const Eigen::Isometry3d& T_camera_brick, double sigma) {
  Cloud dense;
  ModelConfig fine;
  fine.base_interval = 0.006;
  fine.max_points = 0;
  generate_model(brick, T_camera_brick, fine, dense);
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, static_cast<float>(sigma));
  auto scene = std::make_shared<Cloud>();
  for (const auto& p : dense) {
    const Eigen::Vector3f q = (T_camera_brick.cast<float>() * p.getVector3fMap());
    scene->push_back(pcl::PointXYZ(q.x() + n(rng), q.y() + n(rng), q.z() + n(rng)));
  }
  return scene;
}
}  // namespace

TEST(Icp, RecoversAPoseStartedTenDegreesAndTwoCentimetresOff) {
  const Brick brick = Brick::mbzirc("red");
  Pose6 truth;
  truth << 0.05, 0.35, 1.0, 0.6, 0.4, 0.0;
  const Eigen::Isometry3d T_true = pose_to_transform(truth);
  Pose6 start = truth;
  start[0] += 0.02;
  start[4] += 10.0 * M_PI / 180.0;
  const Eigen::Isometry3d T_start = pose_to_transform(start);

  auto model = std::make_shared<Cloud>();
  generate_model(brick, T_start, ModelConfig{}, *model);
  IcpRegistration icp;
  const IcpResult r = icp.align(scene_of(brick, T_true, 0.001), model, T_start);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  // Point-to-point ICP on a sampled model settles within a few mm / tenths of a degree.
  EXPECT_LT((r.T_camera_brick.translation() - T_true.translation()).norm(), 0.004);
  EXPECT_LT(long_axis_angle(r.T_camera_brick.linear(), T_true.linear()), 1.0 * M_PI / 180.0);
  EXPECT_LT(r.rms, 0.005);   // about the sampling interval plus the noise
  EXPECT_GT(r.inlier_ratio, 0.95);
}

TEST(Icp, EmptyInputGivesAnUnconvergedResult) {
  IcpRegistration icp;
  auto empty = std::make_shared<Cloud>();
  const IcpResult r = icp.align(empty, empty, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(r.converged);
}

// The fuzzer's finding: PCL's kd-tree aborts the process on a non-finite query point. Such
// input (NaN, inf, beyond kMaxCoordinate; or a guess that far) is not registered at all.
TEST(Icp, NonFiniteOrAbsurdInputGivesTheGuessBackUnconverged) {
  const Brick brick = Brick::mbzirc("red");
  Pose6 truth;
  truth << 0.0, 0.3, 1.0, 0.0, 0.2, 0.0;
  const Eigen::Isometry3d T = pose_to_transform(truth);
  auto model = std::make_shared<Cloud>();
  generate_model(brick, T, ModelConfig{}, *model);
  IcpRegistration icp;
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 3e38f}) {
    Cloud::Ptr scene = scene_of(brick, T, 0.001);
    (*scene)[5].y = bad;
    const IcpResult r = icp.align(scene, model, T);
    EXPECT_FALSE(r.converged);
    EXPECT_TRUE(r.T_camera_brick.isApprox(T));
  }
  Eigen::Isometry3d far = T;
  far.translation().x() = 1e30;
  EXPECT_FALSE(icp.align(scene_of(brick, T, 0.001), model, far).converged);
  EXPECT_TRUE(icp.align(scene_of(brick, T, 0.001), model, T).converged);  // and it still works after
}

TEST(Icp, RejectsABadConfig) {
  IcpConfig c;
  c.max_iterations = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = IcpConfig{};
  c.max_correspondence_distance = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(Icp, FaceGridsAndTheKdTreeGiveTheSameFit) {
  const Brick brick = Brick::mbzirc("red");
  Pose6 truth;
  truth << -0.05, 0.3, 1.2, 0.55, -0.7, 0.01;
  Pose6 start = truth;
  start[2] += 0.015;
  start[4] -= 6.0 * M_PI / 180.0;
  const Eigen::Isometry3d T_start = pose_to_transform(start);
  auto model = std::make_shared<Cloud>();
  const ModelInfo info = generate_model(brick, T_start, ModelConfig{}, *model);
  const auto scene = scene_of(brick, pose_to_transform(truth), 0.0015);
  IcpRegistration icp;
  icp.set_model(model, &info);
  const IcpResult grid = icp.align(scene, T_start);
  IcpConfig tree_config;
  tree_config.use_face_grids = false;
  IcpRegistration icp_tree(tree_config);
  icp_tree.set_model(model, &info);
  const IcpResult tree = icp_tree.align(scene, T_start);
  // The same exact nearest neighbours, so the same fit up to float rounding and ties (which
  // send the two down slightly different paths over ~20 iterations).
  const Eigen::Isometry3d T_true = pose_to_transform(truth);
  for (const IcpResult* r : {&grid, &tree}) {
    EXPECT_LT((r->T_camera_brick.translation() - T_true.translation()).norm(), 0.004);
    EXPECT_LT(long_axis_angle(r->T_camera_brick.linear(), T_true.linear()), 0.5 * M_PI / 180.0);
  }
  EXPECT_LT((grid.T_camera_brick.translation() - tree.T_camera_brick.translation()).norm(), 0.003);
  EXPECT_NEAR(grid.rms, tree.rms, 1e-4);
}

TEST(Icp, TheFusedLoopGivesPclsPosesIterationsAndVerdicts) {
  // From a tracked start and from an initialisation-like one, with and without noise, and at
  // an iteration cap that stops it early: the fused loop repeats PCL's ICP step for step.
  const Brick brick = Brick::mbzirc("red");
  Pose6 truth;
  truth << 0.04, 0.32, 1.1, 0.5, 0.9, -0.02;
  const Eigen::Isometry3d T_true = pose_to_transform(truth);
  int compared = 0;
  for (const double offset : {0.004, 0.03}) {
    for (const double sigma : {0.0, 0.002}) {
      for (const int cap : {50, 3}) {
        Pose6 start = truth;
        start[0] += offset;
        start[4] += 10.0 * offset;  // rad: 2.3 and 17 degrees
        const Eigen::Isometry3d T_start = pose_to_transform(start);
        auto model = std::make_shared<Cloud>();
        const ModelInfo info = generate_model(brick, T_start, ModelConfig{}, *model);
        const auto scene = scene_of(brick, T_true, sigma);
        IcpConfig fused_config, pcl_config;
        fused_config.max_iterations = pcl_config.max_iterations = cap;
        pcl_config.fused = false;
        IcpRegistration fused(fused_config), pcl(pcl_config);
        fused.set_model(model, &info);
        pcl.set_model(model, &info);
        const IcpResult a = fused.align(scene, T_start), b = pcl.align(scene, T_start);
        EXPECT_EQ(a.iterations, b.iterations);
        EXPECT_EQ(a.converged, b.converged);
        EXPECT_LT((a.T_camera_brick.matrix() - b.T_camera_brick.matrix()).cwiseAbs().maxCoeff(), 1e-6);
        EXPECT_NEAR(a.rms, b.rms, 1e-9);
        EXPECT_NEAR(a.inlier_ratio, b.inlier_ratio, 1e-12);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 8);
}
