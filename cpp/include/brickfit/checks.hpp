// The argument checks shared by the core and the binding: one home for each. Every one throws
// std::invalid_argument naming the argument, what was expected and what came.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

namespace brickfit {

// T must be finite, its 3x3 block a rotation matrix, its last row [0, 0, 0, 1].
void validate_transform(const Eigen::Isometry3d& T, const char* name);
// R must be finite and a rotation matrix (orthonormal, determinant +1).
void validate_rotation(const Eigen::Matrix3d& R, const char* name);
// image must have this OpenCV type (CV_8UC3: "uint8 (H, W, 3)"; CV_32FC1: "float32 (H, W)")
// and height x width pixels.
void validate_image(const cv::Mat& image, int type, int height, int width, const char* name);
// "uint8 (H, W, 3) image of 480x640": for messages.
std::string describe_image(const cv::Mat& image);

}  // namespace brickfit
