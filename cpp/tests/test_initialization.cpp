#include <gtest/gtest.h>

#include "brickfit/initialization.hpp"
#include "brickfit/pose.hpp"
#include "brickfit/segmentation.hpp"
#include "brickfit/testing/synthetic.hpp"

using namespace brickfit;

namespace {
Cloud points_of(const test::Frame& f, const Brick& brick) {
  Segmenter s;
  EXPECT_TRUE(s.segment(f.rgb, brick.hsv, cv::Rect(), 50).found);
  Cloud cloud;
  s.back_project(f.depth, CameraIntrinsics{}, 0, 0.2f, 10.0f, cloud);
  return cloud;
}
}  // namespace

TEST(Initialization, DefaultCameraIsPitchedDownByQuarterTurn) {
  const Eigen::Matrix3d R = default_T_world_camera().linear();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d forward = R.col(2);
  EXPECT_NEAR(std::asin(-forward.z()), M_PI / 4, 1e-12);
  EXPECT_NEAR(R.col(0).z(), 0.0, 1e-12);  // no roll
}

TEST(Initialization, CentreAndYawOfABrickSeenAlongItsSide) {
  const Brick brick = Brick::mbzirc("red");
  Eigen::Isometry3d T_world_camera;
  const test::Frame f = test::thesis_frame(brick, 0.3, 1.0, 0.0, 0, &T_world_camera);
  const Cloud cloud = points_of(f, brick);
  const double yaw = initial_yaw(cloud, T_world_camera.linear());
  // True yaw 0.3 rad about the world's z; SVD of a 0.3 x 0.2 footprint plus the side face
  // is rough, as the thesis expects: within 15 degrees here.
  EXPECT_LT(std::abs(wrap_half_turn(yaw - 0.3)), 15.0 * M_PI / 180.0);
  const Eigen::Isometry3d T0 = initial_pose(cloud, T_world_camera.linear(), yaw, brick);
  EXPECT_LT((T0.translation() - f.T_camera_brick.translation()).norm(), 0.04);  // rough: ICP reaches 5 cm
  // The brick's up axis is the world's up.
  EXPECT_NEAR((T_world_camera.linear() * T0.linear()).col(2).z(), 1.0, 1e-9);
}
