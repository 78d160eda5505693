// The argument checks shared by the core and the binding: one home for each. Every one throws
// std::invalid_argument naming the argument, what was expected and what came.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "brickfit/cloud.hpp"

namespace brickfit {

// The largest coordinate (metres) a point or a translation may have: far beyond any RGB-D
// camera's range, and small enough that no arithmetic on float points overflows to inf (PCL's
// kd-tree aborts the process on a non-finite query).
constexpr double kMaxCoordinate = 1e5;

// T must be finite, its 3x3 block a rotation matrix, its last row [0, 0, 0, 1], its
// translation within kMaxCoordinate.
void validate_transform(const Eigen::Isometry3d& T, const char* name);
// Whether every point is finite and within kMaxCoordinate (what the registration needs).
bool points_in_range(const Cloud& cloud);
// Whether T is finite and its translation within kMaxCoordinate (a guess the registration can start from).
bool transform_in_range(const Eigen::Isometry3d& T);
// R must be finite and a rotation matrix (orthonormal, determinant +1).
void validate_rotation(const Eigen::Matrix3d& R, const char* name);
// image must have this OpenCV type (CV_8UC3: "uint8 (H, W, 3)"; CV_32FC1: "float32 (H, W)")
// and height x width pixels.
void validate_image(const cv::Mat& image, int type, int height, int width, const char* name);
// "uint8 (H, W, 3) image of 480x640": for messages.
std::string describe_image(const cv::Mat& image);

}  // namespace brickfit
