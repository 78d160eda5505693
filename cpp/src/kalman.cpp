#include "brickfit/kalman.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {
constexpr int kPose[6] = {0, 1, 2, 6, 7, 8};  // rows of H (eq. 6)

void require_non_negative(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(std::string("KalmanConfig.") + name +
                                ": expected finite non-negative values, got " + std::to_string(v));
  }
}
}  // namespace

void KalmanConfig::validate() const {
  for (double v : q) require_non_negative("q", v);
  for (double v : p0) require_non_negative("p0", v);
  for (double v : r) {
    if (!std::isfinite(v) || v <= 0.0) throw std::invalid_argument("KalmanConfig.r: expected positive values");
  }
  if (!(reference_interval > 0.0)) throw std::invalid_argument("KalmanConfig.reference_interval: expected > 0 s");
  if (!(outlier_angle > 0.0)) throw std::invalid_argument("KalmanConfig.outlier_angle: expected > 0 rad");
}

KalmanFilter::KalmanFilter(const KalmanConfig& config) : config_(config) { config_.validate(); }

void KalmanFilter::forget() {
  x_.setZero();
  P_.setZero();
  initialized_ = false;
}

void KalmanFilter::reset(const Pose6& pose) {
  x_.setZero();
  for (int i = 0; i < 6; ++i) x_[kPose[i]] = pose[i];
  x_[7] = wrap_half_turn(x_[7]);
  P_.setZero();
  for (int i = 0; i < 12; ++i) P_(i, i) = config_.p0[i];
  initialized_ = true;
}

void KalmanFilter::predict(double dt) {
  if (!std::isfinite(dt) || dt < 0.0) {
    throw std::invalid_argument("dt: expected a finite non-negative interval in seconds, got " +
                                std::to_string(dt));
  }
  // A of eq. (3)-(4), with the omega_theta coupling that the printed matrix lacks
  // (docs/bricks_and_sensor.md): every pose variable integrates its own velocity.
  Covariance12 A = Covariance12::Identity();
  for (int i : {0, 1, 2, 6, 7, 8}) A(i, i + 3) = dt;
  x_ = A * x_;
  P_ = A * P_ * A.transpose();
  const double scale = dt / config_.reference_interval;
  for (int i = 0; i < 12; ++i) P_(i, i) += config_.q[i] * scale;  // eq. (5)
  x_[6] = wrap_angle(x_[6]);
  x_[7] = wrap_half_turn(x_[7]);
  x_[8] = wrap_angle(x_[8]);
}

Pose6 KalmanFilter::innovation(const Pose6& z) const { return pose_difference(z, pose()); }

bool KalmanFilter::update(const Pose6& z, const Eigen::Matrix<double, 6, 6>* R_measured) {
  const Pose6 y = innovation(z);
  // The matching step (sec. 3.3): an angle too far from its prediction is an outlier.
  for (int i = 3; i < 6; ++i) {
    if (std::abs(y[i]) > config_.outlier_angle) return false;
  }
  // S = H P H' + R, K = P H' S^-1 (eq. 6); H selects rows kPose.
  Eigen::Matrix<double, 12, 6> PHt;
  for (int j = 0; j < 6; ++j) PHt.col(j) = P_.col(kPose[j]);
  Eigen::Matrix<double, 6, 6> S;
  for (int i = 0; i < 6; ++i) S.row(i) = PHt.row(kPose[i]);
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
  if (R_measured) {
    R = *R_measured;
  } else {
    for (int i = 0; i < 6; ++i) R(i, i) = config_.r[i];
  }
  S += R;
  const Eigen::Matrix<double, 12, 6> K = PHt * S.inverse();
  x_ += K * y;
  // Joseph form keeps P symmetric positive semi-definite.
  Eigen::Matrix<double, 12, 12> IKH = Covariance12::Identity();
  for (int j = 0; j < 6; ++j) IKH.col(kPose[j]) -= K.col(j);
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  x_[6] = wrap_angle(x_[6]);
  x_[7] = wrap_half_turn(x_[7]);
  x_[8] = wrap_angle(x_[8]);
  return true;
}

Pose6 KalmanFilter::pose() const {
  Pose6 p;
  for (int i = 0; i < 6; ++i) p[i] = x_[kPose[i]];
  return p;
}

}  // namespace brickfit
