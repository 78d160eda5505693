#include <gtest/gtest.h>

#include "brickfit/pose.hpp"

using namespace brickfit;

TEST(Pose, RoundTripRecoversAllSixVariables) {
  Pose6 p;
  p << 0.1, -0.2, 1.3, 0.6, 1.2, -0.3;
  const Pose6 q = transform_to_pose(pose_to_transform(p));
  EXPECT_LT((p - q).norm(), 1e-12);
}

TEST(Pose, YawOfPlusMinusNinetyDegreesIsRegular) {
  for (double beta : {M_PI_2, -M_PI_2, 0.99 * M_PI_2}) {
    Pose6 p;
    p << 0, 0, 1, 0.6, beta, 0.0;
    EXPECT_NEAR(transform_to_pose(pose_to_transform(p))[4], beta, 1e-9);
  }
}

TEST(Pose, HalfTurnAboutBrickZIsBetaPlusPi) {
  Pose6 p;
  p << 0, 0, 1, 0.5, 0.3, 0.05;
  Eigen::Isometry3d T = pose_to_transform(p);
  T.linear() = T.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose6 q = p;
  q[4] += M_PI;
  EXPECT_LT((pose_to_transform(q).matrix() - T.matrix()).norm(), 1e-12);
}

TEST(Pose, ReferenceAttitudeIsARotation) {
  const Eigen::Matrix3d C = reference_attitude();
  EXPECT_LT((C.transpose() * C - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-15);
}

TEST(Pose, Wrapping) {
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_half_turn(0.6 * M_PI), -0.4 * M_PI, 1e-12);
  EXPECT_NEAR(wrap_half_turn(-M_PI_2), M_PI_2, 1e-12);
}

TEST(Pose, LongAxisAngleIgnoresTheHalfTurn) {
  const Eigen::Matrix3d A = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d B = Eigen::AngleAxisd(0.2 + M_PI + 0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(long_axis_angle(A, B), 0.05, 1e-9);
}
