#include "brickfit/checks.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {
std::string type_name(int type) {
  switch (type) {
    case CV_8UC3: return "uint8 (H, W, 3)";
    case CV_32FC1: return "float32 (H, W)";
    case CV_8UC1: return "uint8 (H, W)";
    case CV_8UC4: return "uint8 (H, W, 4)";
    case CV_64FC1: return "float64 (H, W)";
    case CV_16UC1: return "uint16 (H, W)";
    default: return "OpenCV type " + std::to_string(type);
  }
}

bool is_rotation(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= 1e-4 && R.determinant() > 0.0;
}
}  // namespace

void validate_rotation(const Eigen::Matrix3d& R, const char* name) {
  if (!R.allFinite()) throw std::invalid_argument(std::string(name) + ": expected finite values");
  if (!is_rotation(R)) {
    throw std::invalid_argument(std::string(name) + ": expected a rotation matrix (orthonormal, determinant +1)");
  }
}

void validate_transform(const Eigen::Isometry3d& T, const char* name) {
  if (!T.matrix().allFinite()) throw std::invalid_argument(std::string(name) + ": expected finite values");
  if (!is_rotation(T.linear())) {
    throw std::invalid_argument(std::string(name) +
                                ": expected a rigid transform (its 3x3 block a rotation matrix)");
  }
  if ((T.matrix().row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw std::invalid_argument(std::string(name) + ": expected the last row to be [0, 0, 0, 1]");
  }
  if (T.translation().cwiseAbs().maxCoeff() > kMaxCoordinate) {
    throw std::invalid_argument(std::string(name) + ": expected a translation within " +
                                std::to_string(static_cast<int>(kMaxCoordinate)) + " m, got one of " +
                                std::to_string(T.translation().norm()) + " m");
  }
}

bool transform_in_range(const Eigen::Isometry3d& T) {
  return T.matrix().allFinite() && T.translation().cwiseAbs().maxCoeff() <= kMaxCoordinate;
}

bool points_in_range(const Cloud& cloud) {
  const float limit = static_cast<float>(kMaxCoordinate);
  for (const auto& p : cloud) {
    // !(|v| <= limit) is true for NaN as well.
    if (!(std::abs(p.x) <= limit && std::abs(p.y) <= limit && std::abs(p.z) <= limit)) return false;
  }
  return true;
}

std::string describe_image(const cv::Mat& image) {
  return type_name(image.type()) + " image of " + std::to_string(image.rows) + "x" + std::to_string(image.cols);
}

void validate_image(const cv::Mat& image, int type, int height, int width, const char* name) {
  if (image.type() != type || image.rows != height || image.cols != width) {
    throw std::invalid_argument(std::string(name) + ": expected a " + type_name(type) + " image of " +
                                std::to_string(height) + "x" + std::to_string(width) + " pixels, got a " +
                                describe_image(image));
  }
}

}  // namespace brickfit
