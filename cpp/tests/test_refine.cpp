#include <gtest/gtest.h>

#include "brickfit/refine.hpp"
#include "brickfit/segmentation.hpp"
#include "brickfit/testing/synthetic.hpp"

using namespace brickfit;

namespace {
// A brick seen broadside (its length across the line of sight) 1.5 m ahead of a camera
// 0.7 m high: its end faces are edge-on, so depth hardly fixes its position along x.
struct Broadside {
  Brick brick = Brick::mbzirc("red");
  CameraIntrinsics camera;
  test::Frame frame;
  Cloud scene;
  std::vector<Eigen::Vector2f> outline;

  explicit Broadside(double yaw = M_PI_2) {
    const Eigen::Isometry3d T_world_brick = test::brick_on_ground(brick, 1.5, 0.0, yaw);
    const Eigen::Isometry3d T_world_camera =
        test::camera_looking_at({0.0, 0.0, 0.7}, T_world_brick.translation());
    frame = test::render(camera, brick, T_world_camera, T_world_brick, 0.002, 3);
    Segmenter seg;
    EXPECT_TRUE(seg.segment(frame.rgb, brick.hsv, cv::Rect(), 50, 2).found);
    seg.back_project(frame.depth, camera, 500, 0.2f, 10.0f, scene);
    seg.outline(outline);
  }
  // The true pose slid along the brick's own x by dx metres.
  Eigen::Isometry3d slid(double dx) const {
    return frame.T_camera_brick * Eigen::Translation3d(dx, 0.0, 0.0);
  }
  double error_along_x(const Eigen::Isometry3d& T) const {
    return (frame.T_camera_brick.inverse() * T).translation().x();
  }
};
}  // namespace

TEST(Refine, TheSilhouettePullsABroadsideBrickBackAlongItsLength) {
  const Broadside b;
  ASSERT_GT(b.scene.size(), 100u);
  ASSERT_GT(b.outline.size(), 50u);
  const RefineResult r = refine_pose(b.scene, b.outline, b.brick, b.camera, b.slid(0.02), RefineConfig{});
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.converged);
  // 2 cm off along the length: back to within 2 mm of the truth (a pixel is 2.9 mm at 1.6 m).
  EXPECT_LT(std::abs(b.error_along_x(r.T_camera_brick)), 0.002);
  EXPECT_LT((r.T_camera_brick.translation() - b.frame.T_camera_brick.translation()).norm(), 0.003);
  EXPECT_LT(r.edge_rms, 1.5);
}

TEST(Refine, DepthAloneLeavesTheLengthOfABroadsideBrickWeak) {
  const Broadside b;
  const RefineResult r = refine_pose(b.scene, b.outline, b.brick, b.camera, b.frame.T_camera_brick, RefineConfig{});
  ASSERT_TRUE(r.ok);
  // Depth alone: x (the length) is by far the least constrained translation...
  EXPECT_GT(r.depth_only_sigma[0], 3.0 * r.depth_only_sigma[1]);
  EXPECT_GT(r.depth_only_sigma[0], 3.0 * r.depth_only_sigma[2]);
  // ...and with the silhouette the pose's covariance is still largest along x, but bounded.
  const Eigen::Vector3d sd = r.covariance.diagonal().head<3>().cwiseSqrt();
  EXPECT_GT(sd[0], sd[1]);
  EXPECT_GT(sd[0], sd[2]);
  EXPECT_LT(sd[0], 0.005);
  EXPECT_LT(sd[0], r.depth_only_sigma[0]);
}

TEST(Refine, EndOnTheWidthIsTheWeakAxis) {
  const Broadside b(0.0);  // the length along the line of sight
  const RefineResult r = refine_pose(b.scene, b.outline, b.brick, b.camera, b.frame.T_camera_brick, RefineConfig{});
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.depth_only_sigma[1], 3.0 * r.depth_only_sigma[0]);
}

TEST(Refine, WithoutTheOutlineTheSlideIsOnlyPartlyUndone) {
  const Broadside b;
  RefineConfig depth_only;
  depth_only.use_silhouette = false;
  const RefineResult without = refine_pose(b.scene, {}, b.brick, b.camera, b.slid(0.02), depth_only);
  const RefineResult with = refine_pose(b.scene, b.outline, b.brick, b.camera, b.slid(0.02), RefineConfig{});
  ASSERT_TRUE(without.ok);
  ASSERT_TRUE(with.ok);
  EXPECT_EQ(without.edge_points, 0);
  EXPECT_LT(std::abs(b.error_along_x(with.T_camera_brick)), std::abs(b.error_along_x(without.T_camera_brick)));
}

TEST(Refine, TooFewPointsOrABadGuessGiveNoResult) {
  const Broadside b;
  const RefineResult none = refine_pose(Cloud{}, {}, b.brick, b.camera, b.frame.T_camera_brick, RefineConfig{});
  EXPECT_FALSE(none.ok);
  Eigen::Isometry3d nan = b.frame.T_camera_brick;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(refine_pose(b.scene, b.outline, b.brick, b.camera, nan, RefineConfig{}).ok);
}

TEST(Refine, RejectsABadConfig) {
  RefineConfig c;
  c.pixel_sigma = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = RefineConfig{};
  c.max_iterations = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(Segmenter, TheOutlineLeavesOutTheSearchedRegionsBorder) {
  const Broadside b;
  Segmenter seg;
  const cv::Rect box = [&] {
    Segmenter full;
    return full.segment(b.frame.rgb, b.brick.hsv, cv::Rect(), 50).bbox;
  }();
  // A region that cuts the brick's right half off.
  const cv::Rect cut(box.x - 10, box.y - 10, box.width / 2 + 10, box.height + 20);
  ASSERT_TRUE(seg.segment(b.frame.rgb, b.brick.hsv, cut, 50).found);
  EXPECT_TRUE(seg.clipped_by_region());
  std::vector<Eigen::Vector2f> outline;
  seg.outline(outline);
  ASSERT_FALSE(outline.empty());
  for (const auto& p : outline) EXPECT_LT(p.x(), cut.br().x - 1);
  Segmenter whole;
  ASSERT_TRUE(whole.segment(b.frame.rgb, b.brick.hsv, cv::Rect(), 50).found);
  EXPECT_FALSE(whole.clipped_by_region());
}
