#include <gtest/gtest.h>

#include "brickfit/pose.hpp"
#include "brickfit/tracker.hpp"
#include "brickfit/testing/synthetic.hpp"

using namespace brickfit;

namespace {
constexpr double kDeg = M_PI / 180.0;

double centre_error(const Estimate& e, const test::Frame& f) {
  return (e.T_camera_brick.translation() - f.T_camera_brick.translation()).norm();
}
double axis_error(const Estimate& e, const test::Frame& f) {
  return long_axis_angle(e.T_camera_brick.linear(), f.T_camera_brick.linear());
}
}  // namespace

class TrackerYaw : public ::testing::TestWithParam<double> {};

TEST_P(TrackerYaw, KfModeFindsTheBrickAtOneMetre) {
  const Brick brick = Brick::mbzirc("red");
  TrackerConfig cfg;
  Tracker tracker(CameraIntrinsics{}, brick, cfg);
  Eigen::Isometry3d T_world_camera;
  Estimate e;
  test::Frame f;
  for (unsigned k = 0; k < 5; ++k) {
    f = test::thesis_frame(brick, GetParam() * kDeg, 1.0, 0.0015, k, &T_world_camera);
    e = tracker.update(f.rgb, f.depth, &T_world_camera);
    ASSERT_TRUE(e.valid) << "frame " << k << ": " << status_name(e.status);
  }
  EXPECT_FALSE(e.reinitialized);
  EXPECT_TRUE(e.used_roi);
  // Tolerances: about twice what ICP on a 2 cm-sampled model leaves at 1.5 mm noise.
  EXPECT_LT(centre_error(e, f), 0.008);
  EXPECT_LT(axis_error(e, f), 3.0 * kDeg);
  EXPECT_LT(e.rms, 0.006);
}

INSTANTIATE_TEST_SUITE_P(Yaws, TrackerYaw, ::testing::Values(-90.0, -45.0, 0.0, 30.0, 75.0, 90.0));

TEST(Tracker, NoBrickAndNoDepthAreInvalidNotErrors) {
  const Brick brick = Brick::mbzirc("red");
  Tracker tracker(CameraIntrinsics{}, brick);
  cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0f));
  Estimate e = tracker.update(rgb, depth);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.status, Status::no_brick);

  const test::Frame f = test::thesis_frame(brick, 0.0);
  cv::Mat nan_depth(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  e = tracker.update(f.rgb, nan_depth);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.status, Status::too_few_points);
  // The next good frame re-initialises.
  e = tracker.update(f.rgb, f.depth);
  EXPECT_TRUE(e.valid);
  EXPECT_TRUE(e.reinitialized);
}

TEST(Tracker, WrongInputsThrowNamingTheArgument) {
  Tracker tracker(CameraIntrinsics{}, Brick::mbzirc("red"));
  cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(0));
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0f));
  try {
    tracker.update(cv::Mat(240, 320, CV_8UC3), depth);
    FAIL();
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("rgb"), std::string::npos);
  }
  EXPECT_THROW(tracker.update(rgb, cv::Mat(480, 640, CV_64FC1)), std::invalid_argument);
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_THROW(tracker.update(rgb, depth, &skew), std::invalid_argument);
  EXPECT_THROW(Tracker(CameraIntrinsics{-1, 525, 319.5, 239.5, 640, 480}, Brick::mbzirc("red")),
               std::invalid_argument);
  EXPECT_THROW(parse_mode("fast"), std::invalid_argument);
}

TEST(Tracker, InitAndSingleModesGiveAPoseEveryFrame) {
  const Brick brick = Brick::mbzirc("red");
  // single starts from yaw 0, so it is given a brick near it; init finds the yaw itself.
  for (const auto& [mode, yaw] : {std::pair{"init", 20.0}, std::pair{"single", 8.0}}) {
    Eigen::Isometry3d T_world_camera;
    const test::Frame f = test::thesis_frame(brick, yaw * kDeg, 1.0, 0.0015, 3, &T_world_camera);
    TrackerConfig cfg;
    cfg.mode = parse_mode(mode);
    Tracker tracker(CameraIntrinsics{}, brick, cfg);
    const Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera);
    ASSERT_TRUE(e.valid) << mode;
    EXPECT_FALSE(e.reinitialized) << mode;  // only kf re-initialises
    EXPECT_LT(centre_error(e, f), 0.01) << mode;
    EXPECT_LT(axis_error(e, f), 3.0 * kDeg) << mode;
  }
}
