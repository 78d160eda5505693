#include <gtest/gtest.h>

#include "brickfit/kalman.hpp"

using namespace brickfit;

TEST(Kalman, TracksAConstantVelocity) {
  KalmanFilter kf;
  Pose6 z;
  z << 0.0, 0.3, 2.0, 0.6, 0.2, 0.0;
  kf.reset(z);
  const double dt = 1.0 / 30.0, vz = -0.5, wb = 0.3;  // m/s, rad/s
  for (int k = 1; k <= 90; ++k) {
    kf.predict(dt);
    Pose6 m = z;
    m[2] += vz * dt * k;
    m[4] += wb * dt * k;
    ASSERT_TRUE(kf.update(m));
  }
  EXPECT_NEAR(kf.state()[5], vz, 0.05);
  EXPECT_NEAR(kf.state()[10], wb, 0.05);
  EXPECT_NEAR(kf.pose()[2], 2.0 + vz * 3.0, 0.01);
}

TEST(Kalman, PredictIntegratesEveryVelocityIncludingTheta) {
  KalmanFilter kf;
  kf.reset(Pose6::Zero());
  Pose6 m = Pose6::Zero();
  m[5] = 0.1;  // theta moves 0.1 rad/frame
  for (int k = 1; k <= 30; ++k) {
    kf.predict(1.0 / 30.0);
    m[5] = 0.01 * k;
    ASSERT_TRUE(kf.update(m));
  }
  const double before = kf.pose()[5];
  kf.predict(1.0);
  EXPECT_GT(kf.pose()[5] - before, 0.15);  // omega_theta ~0.3 rad/s carries theta on
}

TEST(Kalman, OutlierAngleIsRejectedAndLeavesTheState) {
  KalmanFilter kf;
  Pose6 z;
  z << 0, 0, 1, 0.6, 0.2, 0.0;
  kf.reset(z);
  kf.predict(1.0 / 30.0);
  const auto before = kf.state();
  Pose6 bad = z;
  bad[3] += M_PI / 3;  // alpha 60 degrees off
  EXPECT_FALSE(kf.update(bad));
  EXPECT_EQ(kf.state(), before);
}

TEST(Kalman, YawNearNinetyDegreesDoesNotFlip) {
  KalmanFilter kf;
  Pose6 z;
  z << 0, 0, 1, 0.6, M_PI_2 - 0.02, 0.0;
  kf.reset(z);
  // The same brick measured as -90 + 0.02 degrees (its half-turn symmetry): an innovation of
  // 0.04 rad, not of nearly pi.
  Pose6 m = z;
  m[4] = -M_PI_2 + 0.02;
  kf.predict(1.0 / 30.0);
  EXPECT_NEAR(kf.innovation(m)[4], 0.04, 1e-9);
  EXPECT_TRUE(kf.update(m));
  EXPECT_NEAR(std::abs(kf.pose()[4]), M_PI_2, 0.03);
}

TEST(Kalman, RejectsBadIntervalsAndConfigs) {
  KalmanFilter kf;
  EXPECT_THROW(kf.predict(-0.1), std::invalid_argument);
  EXPECT_THROW(kf.predict(std::nan("")), std::invalid_argument);
  KalmanConfig c;
  c.r[0] = 0.0;
  EXPECT_THROW(KalmanFilter{c}, std::invalid_argument);
}

TEST(Kalman, ForgetLeavesItUninitialisedUntilTheNextReset) {
  KalmanFilter kf;
  Pose6 p;
  p << 0.1, 0.2, 1.0, 0.3, 0.4, 0.0;
  kf.reset(p);
  kf.predict(0.1);
  kf.forget();
  EXPECT_FALSE(kf.initialized());
  EXPECT_EQ(kf.state().norm(), 0.0);
  kf.reset(p);
  EXPECT_TRUE(kf.initialized());
  EXPECT_NEAR((kf.pose() - p).norm(), 0.0, 1e-12);
}
