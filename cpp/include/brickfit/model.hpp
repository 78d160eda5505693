// Brick model generation from a predicted pose (thesis sec. 3.2, Fig. 4-6, eq. 1-2).
#pragma once

#include <Eigen/Geometry>
#include <array>

#include "brickfit/brick.hpp"
#include "brickfit/cloud.hpp"

namespace brickfit {

// The most points a model ever has, whatever the brick and the interval (st grows to fit).
constexpr int kMaxModelPoints = 1000000;

struct ModelConfig {
  // The base sampling interval st of eq. (2), metres.
  double base_interval = 0.01;
  // If the faces would take more points than this (long bricks), st grows to fit; 0: only
  // the hard limit kMaxModelPoints.
  int max_points = 3000;
  // Face 1 (or face 2/4) is left out while the view angle is within this of +-pi/2 (or 0),
  // i.e. while the camera sees it edge-on. 0 keeps eq. (1)'s three faces always.
  double grazing_angle = 5.0 * M_PI / 180.0;
  void validate() const;  // throws std::invalid_argument naming the field
};

// Face numbering (thesis Fig. 4), on the brick as the camera sees it. The brick's
// 180-degree symmetry about its z axis makes "which long side" irrelevant, so:
//   face 1: the long side (normal +-y) facing the camera;
//   face 2 / face 4: the end faces (normal +-x); face 2 is the one seen when beta+gamma > 0;
//   face 3: the top (normal +-z, the one facing the camera; +z for a camera above the brick).
//
// beta + gamma, the "view angle": the horizontal angle, in the brick's frame, between the
// face-1 normal and the line of sight from the brick's centre to the camera, in
// [-pi/2, pi/2]. For a level camera it is, up to sign, the brick's yaw beta about the
// camera's vertical axis (pose.hpp) combined with the bearing gamma of the brick's centre
// (the thesis's beta + gamma; with pose.hpp's signs it is beta - atan2(x, z)). Computing it
// from the geometry keeps it right for a pitched or rolled camera. It is positive when the
// camera sits on the +x side of face 1 (folded to the camera's side).
// One face's regular grid of model points: the face lies at `offset` along `axis` (0, 1, 2
// for the brick's x, y, z); the points span the other two axes a = (axis + 1) % 3 and
// b = (axis + 2) % 3 at a_min + i a_step, b_min + j b_step, and sit in the cloud at index
// first + i nb + j. The closest grid point to any query is then found in constant time.
struct FaceGrid {
  int axis = 0;
  float offset = 0, a_min = 0, b_min = 0, a_step = 1, b_step = 1;
  int na = 0, nb = 0, first = 0;
};

struct ModelInfo {
  double view_angle = 0.0;                 // beta + gamma, radians
  std::array<int, 3> faces{{1, 3, 2}};     // eq. (1); 0 where a grazing face was left out
  std::array<double, 3> intervals{};       // eq. (2), metres, in the order of faces
  int points = 0;
  std::array<FaceGrid, 3> grids{};         // the faces sampled, grids[0, grid_count)
  int grid_count = 0;
};

// The index of the model point closest to q (brick frame) and its squared distance: exact
// nearest neighbour over the model's face grids, in constant time. -1 without grids.
int nearest_model_point(const ModelInfo& model, const Eigen::Vector3f& q, float& squared_distance);

// The camera's position in the brick frame, given T_camera_brick.
Eigen::Vector3d camera_in_brick(const Eigen::Isometry3d& T_camera_brick);
double view_angle(const Eigen::Vector3d& camera_in_brick);

// Writes the model's points, in the brick frame, into out (cleared first).
ModelInfo generate_model(const Brick& brick, const Eigen::Isometry3d& T_camera_brick,
                         const ModelConfig& config, Cloud& out);

}  // namespace brickfit
