// The 12-state constant-velocity Kalman filter that closes the loop (thesis sec. 3.3,
// eq. 3-6, Fig. 7), with its outlier test.
#pragma once

#include <Eigen/Core>
#include <array>

#include "brickfit/pose.hpp"

namespace brickfit {

// eq. (4): x = [X, Y, Z, vx, vy, vz, alpha, beta, theta, w_alpha, w_beta, w_theta] in the
// camera frame, or in the tracker's world filter frame (filter_frame_T_world, tracker.hpp)
// (metres, radians, and per second). The angles are those of pose.hpp.
using State12 = Eigen::Matrix<double, 12, 1>;
using Covariance12 = Eigen::Matrix<double, 12, 12>;

struct KalmanConfig {
  // eq. (5). The thesis's A couples each velocity with a 1, so its time step is one frame
  // and its velocities are per frame. Here velocities are per second, so its values are
  // divided by reference_interval^2: diag(0 0 0 .05 .05 .05 0 0 0 .01 .1 .01) / (1/30 s)^2.
  // Q is added once per reference_interval, scaled with the actual frame interval.
  std::array<double, 12> q{{0, 0, 0, 45.0, 45.0, 45.0, 0, 0, 0, 9.0, 90.0, 9.0}};
  // eq. (6): measurement noise of [X, Y, Z, alpha, beta, theta].
  std::array<double, 6> r{{0.01, 0.01, 0.01, M_PI / 18, M_PI / 18, M_PI / 18}};
  // P0 (sec. 3.3); its velocity entries are 0, so no unit conversion is needed.
  std::array<double, 12> p0{{0.1, 0.1, 0.1, 0, 0, 0, 0.3, 0.1, 0.3, 0, 0, 0}};
  double reference_interval = 1.0 / 30.0;  // seconds
  // The matching step: an angle further than this from its prediction is an outlier.
  double outlier_angle = M_PI / 4;
  void validate() const;  // throws std::invalid_argument naming the field
};

class KalmanFilter {
 public:
  explicit KalmanFilter(const KalmanConfig& config = KalmanConfig{});

  // x0 of eq. (11) (or any pose), zero velocity, P = P0.
  void reset(const Pose6& pose);
  // Forgets the state: not initialised until the next reset(pose). The config stays.
  void forget();
  // eq. (3): x_k = x_{k-1} + v dt, v_k = v_{k-1} + w, over dt seconds.
  void predict(double dt);
  // The measured pose minus the predicted one, angles wrapped (beta modulo pi: symmetry).
  Pose6 innovation(const Pose6& measured) const;
  // True when the measurement passes the matching step and was fused; false when it is an
  // outlier (the state is left as predicted). R: the measurement's covariance, or null for
  // eq. (6)'s fixed config.r.
  bool update(const Pose6& measured, const Eigen::Matrix<double, 6, 6>* R = nullptr);

  bool initialized() const { return initialized_; }
  Pose6 pose() const;
  const State12& state() const { return x_; }
  const Covariance12& covariance() const { return P_; }
  const KalmanConfig& config() const { return config_; }

 private:
  KalmanConfig config_;
  State12 x_ = State12::Zero();
  Covariance12 P_ = Covariance12::Zero();
  bool initialized_ = false;
};

}  // namespace brickfit
