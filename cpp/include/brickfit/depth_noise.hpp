// A Kinect v1-like depth noise model for simulated depth images (docs/bricks_and_sensor.md;
// Nguyen, Izadi, Lovell 2012): lateral jitter, axial noise, disparity quantisation, range and
// incidence cut-offs. The arithmetic is brickfit.sim.noise's (the Python reference), one
// pixel at a time, in the same order of operations; the random draws come from the caller.
#pragma once

#include <cstddef>

namespace brickfit {

struct DepthNoiseModel {
  double baseline = 0.075;        // m
  double disparity_step = 0.125;  // px
  double min_range = 0.5;         // m
  double max_range = 4.5;         // m
  double max_incidence = 1.4660765716752369;  // rad (84 degrees)
  bool axial = true;
  bool lateral = true;
  bool quantise = true;

  // Throws std::invalid_argument naming the field (as KinectNoise's checks).
  void validate() const;
};

// Angle (rad) between each pixel's ray and the surface normal from the depth image's
// gradients (central differences, one-sided at the borders, as numpy.gradient), 0 where the
// normal is zero or undefined. depth: h x w, row-major, metres (0 = none; must be finite).
// Throws std::invalid_argument for an image smaller than 2 x 2 or non-positive fx, fy.
void incidence_angle(const double* depth, int height, int width, double fx, double fy, double cx,
                     double cy, double* theta);

// The noisy image of `depth` (h x w, row-major, metres, 0 / NaN / inf = no data) into `out`
// (float32, 0 = no data). shift_u, shift_v: standard normal draws per pixel for the lateral
// jitter (used when model.lateral); axial: for the axial noise (when model.axial); a null
// pointer where the model does not use it. `work`: 2 h w doubles of scratch.
void apply_depth_noise(const DepthNoiseModel& model, const double* depth, int height, int width,
                       double fx, double fy, double cx, double cy, const double* shift_u,
                       const double* shift_v, const double* axial, double* work, float* out);

}  // namespace brickfit
