#include <gtest/gtest.h>

#include <random>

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

namespace {
// A camera 0.7 m high swaying sideways (+-8 cm, 0.7 Hz) while it drives from 2.0 m towards
// a red brick seen broadside, aiming at it: frame k of 30 per second.
struct Sway {
  Brick brick = Brick::mbzirc("red");
  Eigen::Isometry3d T_world_brick = test::brick_on_ground(brick, 2.0, 0.0, M_PI_2);
  Eigen::Isometry3d camera(int k) const {
    const double t = k / 30.0;
    const Eigen::Vector3d eye(0.3 * t, 0.08 * std::sin(2.0 * M_PI * 0.7 * t), 0.7);
    return test::camera_looking_at(eye, T_world_brick.translation());
  }
};
}  // namespace

TEST(Tracker, ABroadsideBrickSeenFromASwayingCameraStaysPutAlongItsLength) {
  const Sway sway;
  Tracker tracker(CameraIntrinsics{}, sway.brick);
  TrackerConfig thesis;
  thesis.refine.enabled = false;
  thesis.world_frame_filter = false;
  Tracker before(CameraIntrinsics{}, sway.brick, thesis);
  double worst = 0.0, worst_before = 0.0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Isometry3d T_world_camera = sway.camera(k);
    const test::Frame f = test::render(CameraIntrinsics{}, sway.brick, T_world_camera, sway.T_world_brick, 0.003, k);
    const Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera, k / 30.0);
    ASSERT_TRUE(e.valid) << "frame " << k << ": " << status_name(e.status);
    EXPECT_TRUE(e.world_filter && e.refined);
    const double along = (f.T_camera_brick.inverse() * e.T_camera_brick).translation().x();
    worst = std::max(worst, std::abs(along));
    const Estimate b = before.update(f.rgb, f.depth, &T_world_camera, k / 30.0);
    if (b.valid) worst_before = std::max(worst_before, std::abs((f.T_camera_brick.inverse() * b.T_camera_brick).translation().x()));
    // The pose covariance says the length is its least certain translation.
    const Eigen::Vector3d var = e.pose_covariance.diagonal().head<3>();
    EXPECT_GT(var[0], var[1]);
    EXPECT_GT(var[0], var[2]);
    EXPECT_GT(e.depth_only_sigma[0], e.depth_only_sigma[1]);
  }
  // 3 mm: one pixel is 3.8 mm at 2 m; the thesis's registration slid further along it.
  EXPECT_LT(worst, 0.003);
  EXPECT_GT(worst_before, worst);
}

TEST(Tracker, OdometryWithDriftAndJitterStillTracks) {
  const Sway sway;
  Tracker tracker(CameraIntrinsics{}, sway.brick);
  Tracker exact(CameraIntrinsics{}, sway.brick);  // given the true camera poses
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  double travelled = 0.0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Isometry3d T_world_camera = sway.camera(k);
    if (k) travelled += (T_world_camera.translation() - sway.camera(k - 1).translation()).norm();
    // Odometry: 2 cm per metre travelled along a fixed direction, 3 mm and 0.3 deg of jitter.
    Eigen::Isometry3d T_odom_world = Eigen::Isometry3d::Identity();
    T_odom_world.translation() = 0.02 * travelled * Eigen::Vector3d(0.6, 0.8, 0.0) +
                                 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    T_odom_world.linear() =
        Eigen::AngleAxisd(0.3 * kDeg * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
    const Eigen::Isometry3d T_odom_camera = T_odom_world * T_world_camera;
    const test::Frame f = test::render(CameraIntrinsics{}, sway.brick, T_world_camera, sway.T_world_brick, 0.003, k);
    const Estimate e = tracker.update(f.rgb, f.depth, &T_odom_camera, k / 30.0);
    const Estimate x = exact.update(f.rgb, f.depth, &T_world_camera, k / 30.0);
    ASSERT_TRUE(e.valid && x.valid) << "frame " << k << ": " << status_name(e.status);
    EXPECT_TRUE(e.world_filter);
    EXPECT_LT(centre_error(e, f), 0.004) << "frame " << k;
    EXPECT_LT(axis_error(e, f), 1.0 * kDeg) << "frame " << k;
    // Within 2 mm of what the true camera poses give, frame by frame.
    EXPECT_LT((e.T_camera_brick.translation() - x.T_camera_brick.translation()).norm(), 0.002) << "frame " << k;
  }
}

TEST(Tracker, ABrickCutByThePredictedRegionIsLookedForInTheWholeFrame) {
  const Brick brick = Brick::mbzirc("red");
  Tracker tracker(CameraIntrinsics{}, brick);
  const Eigen::Isometry3d T_world_camera = test::camera_looking_at({0.0, 0.0, 0.7}, {1.2, 0.0, 0.1});
  for (int k = 0; k < 3; ++k) {
    const test::Frame f = test::render(CameraIntrinsics{}, brick, T_world_camera,
                                       test::brick_on_ground(brick, 1.2, 0.0, 0.3), 0.002, k);
    ASSERT_TRUE(tracker.update(f.rgb, f.depth, &T_world_camera).valid);
  }
  // The brick jumps 0.2 m sideways (about 90 pixels): the region predicted where it was
  // holds only a part of it.
  const test::Frame f = test::render(CameraIntrinsics{}, brick, T_world_camera,
                                     test::brick_on_ground(brick, 1.2, 0.2, 0.3), 0.002, 9);
  const Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera);
  ASSERT_TRUE(e.valid) << status_name(e.status);
  EXPECT_TRUE(e.region_clipped);  // the region held a part of it: looked for again
  EXPECT_FALSE(e.used_roi);
  EXPECT_EQ(e.roi, cv::Rect(0, 0, 640, 480));
  EXPECT_LT(centre_error(e, f), 0.004);
}

TEST(Tracker, TheFilterRestartsWhenTheCamerasPoseComesOrGoes) {
  const Brick brick = Brick::mbzirc("red");
  Tracker tracker(CameraIntrinsics{}, brick);
  Eigen::Isometry3d T_world_camera;
  auto frame = [&](unsigned k) { return test::thesis_frame(brick, 0.4, 1.0, 0.0015, k, &T_world_camera); };
  test::Frame f = frame(0);
  Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera);
  ASSERT_TRUE(e.valid && e.world_filter && e.reinitialized);
  f = frame(1);
  e = tracker.update(f.rgb, f.depth, &T_world_camera);
  ASSERT_TRUE(e.valid && e.world_filter && !e.reinitialized);
  EXPECT_TRUE(e.T_world_brick.isApprox(T_world_camera * e.T_camera_brick));
  f = frame(2);
  e = tracker.update(f.rgb, f.depth);  // no pose: the camera-frame filter, from scratch
  ASSERT_TRUE(e.valid);
  EXPECT_FALSE(e.world_filter);
  EXPECT_TRUE(e.reinitialized);
  EXPECT_TRUE(e.T_world_brick.isApprox(Eigen::Isometry3d::Identity()));
  f = frame(3);
  e = tracker.update(f.rgb, f.depth, &T_world_camera);
  EXPECT_TRUE(e.valid && e.world_filter && e.reinitialized);
  tracker.reset();
  f = frame(4);
  e = tracker.update(f.rgb, f.depth);
  EXPECT_TRUE(e.valid && !e.world_filter && e.reinitialized);
}

TEST(Tracker, AFitThatCannotConvergeIsNeverValid) {
  const Brick brick = Brick::mbzirc("red");
  TrackerConfig cfg;
  cfg.refine.max_iterations = 1;    // one step cannot reach the tolerances...
  cfg.refine.step_tolerance = 1e-9;
  cfg.refine.cost_tolerance = 1e-12;
  Tracker tracker(CameraIntrinsics{}, brick, cfg);
  Eigen::Isometry3d T_world_camera;
  for (unsigned k = 0; k < 3; ++k) {
    const test::Frame f = test::thesis_frame(brick, 0.4, 1.0, 0.0015, k, &T_world_camera);
    const Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera);
    EXPECT_FALSE(e.valid);  // ...so every fit is reported, none passed as valid
    EXPECT_EQ(e.status, Status::not_converged) << status_name(e.status);
  }
}
