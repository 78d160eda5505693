// The pinhole camera's box silhouette (camera.hpp): its area and the share inside the image.
#include <gtest/gtest.h>

#include <cmath>

#include "brickfit/camera.hpp"

using namespace brickfit;

namespace {
Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}
}  // namespace

TEST(Camera, BoxSilhouetteInViewHasTheFrontFacesArea) {
  const CameraIntrinsics cam;
  const Eigen::Vector3d half(0.15, 0.10, 0.10);
  const Silhouette s = box_silhouette(cam, half, at(0.0, 0.0, 2.0));
  // seen face-on from its axis: the hull is the near face's square, 0.3 x 0.2 m at 1.9 m
  const double expected = (cam.fx * 0.30 / 1.9) * (cam.fy * 0.20 / 1.9);
  EXPECT_NEAR(s.area, expected, 1e-3 * expected);
  EXPECT_DOUBLE_EQ(s.in_image, 1.0);
}

TEST(Camera, BoxSilhouetteHalfOutOfTheImageIsHalfIn) {
  const CameraIntrinsics cam;
  const Eigen::Vector3d half(0.15, 0.10, 0.001);  // a plate facing the camera: its hull a rectangle
  // its centre projected onto the image's right edge (u = width - 0.5)
  const double z = 2.0, u = cam.width - 0.5;
  const Silhouette s = box_silhouette(cam, half, at((u - cam.cx) * z / cam.fx, 0.0, z));
  EXPECT_GT(s.area, 0.0);
  EXPECT_NEAR(s.in_image, 0.5, 0.005);
}

TEST(Camera, BoxSilhouetteBehindOrAtTheCameraIsNone) {
  const CameraIntrinsics cam;
  const Eigen::Vector3d half(0.15, 0.10, 0.10);
  for (const double z : {-1.0, 0.1}) {  // behind; a corner within 5 cm of the camera's plane
    const Silhouette s = box_silhouette(cam, half, at(0.0, 0.0, z));
    EXPECT_EQ(s.area, 0.0);
    EXPECT_EQ(s.in_image, 0.0);
  }
}
