#include "brickfit/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {

// Samples along an extent; clamped so that the count can never overflow (the caller's limit
// then raises the interval).
int samples(double extent, double interval) {
  const double n = std::min(extent / interval, 1e7);
  return std::max(2, static_cast<int>(std::lround(n)) + 1);
}

// A regular grid over a rectangle; `fixed` is the axis (0, 1, 2) held at `offset`, the
// other two span [-a/2, a/2] x [-b/2, b/2] with the given interval.
FaceGrid sample_face(int fixed, double offset, double a, double b, double interval, Cloud& out) {
  const int na = samples(a, interval);
  const int nb = samples(b, interval);
  const int ia = (fixed + 1) % 3;
  const int ib = (fixed + 2) % 3;
  FaceGrid grid;
  grid.axis = fixed;
  grid.offset = static_cast<float>(offset);
  grid.a_min = static_cast<float>(-a / 2);
  grid.b_min = static_cast<float>(-b / 2);
  grid.a_step = static_cast<float>(a / (na - 1));
  grid.b_step = static_cast<float>(b / (nb - 1));
  grid.na = na;
  grid.nb = nb;
  grid.first = static_cast<int>(out.size());
  for (int i = 0; i < na; ++i) {
    for (int j = 0; j < nb; ++j) {
      float p[3];
      p[fixed] = static_cast<float>(offset);
      p[ia] = static_cast<float>(-a / 2 + a * i / (na - 1));
      p[ib] = static_cast<float>(-b / 2 + b * j / (nb - 1));
      out.push_back(pcl::PointXYZ(p[0], p[1], p[2]));
    }
  }
  return grid;
}

}  // namespace

namespace {
float clamp_index(float t, int n) {
  const float top = static_cast<float>(n - 1);
  return t > 0.0f ? (t < top ? t : top) : 0.0f;
}
}  // namespace

int nearest_model_point(const ModelInfo& model, const Eigen::Vector3f& q, float& squared_distance) {
  int best = -1;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (int g = 0; g < model.grid_count; ++g) {
    const FaceGrid& f = model.grids[g];
    const int ia = (f.axis + 1) % 3, ib = (f.axis + 2) % 3;
    // The grid is separable: the nearest point takes the nearest index along each axis.
    // Rounded to the nearest index once clamped to the grid (non-negative: adding a half and
    // truncating rounds it, without a call into libm; NaN clamps to 0).
    const int i = static_cast<int>(clamp_index((q[ia] - f.a_min) / f.a_step, f.na) + 0.5f);
    const int j = static_cast<int>(clamp_index((q[ib] - f.b_min) / f.b_step, f.nb) + 0.5f);
    const float dn = q[f.axis] - f.offset;
    const float da = q[ia] - (f.a_min + i * f.a_step);
    const float db = q[ib] - (f.b_min + j * f.b_step);
    const float d2 = dn * dn + da * da + db * db;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = f.first + i * f.nb + j;
    }
  }
  squared_distance = best_d2;
  return best;
}

Eigen::Vector3d camera_in_brick(const Eigen::Isometry3d& T_camera_brick) {
  return T_camera_brick.inverse().translation();
}

double view_angle(const Eigen::Vector3d& v) {
  // Fold the 180-degree symmetry so that the camera is on the +y side of face 1.
  const double s = v.y() >= 0.0 ? 1.0 : -1.0;
  return std::atan2(s * v.x(), s * v.y());
}

void ModelConfig::validate() const {
  if (!(base_interval > 0.0) || !std::isfinite(base_interval)) {
    throw std::invalid_argument("ModelConfig.base_interval: expected a positive number of metres, got " +
                                std::to_string(base_interval));
  }
  if (max_points < 0 || max_points > kMaxModelPoints) {
    throw std::invalid_argument("ModelConfig.max_points: expected 0 (only the hard limit of " +
                                std::to_string(kMaxModelPoints) + ") up to that limit, got " +
                                std::to_string(max_points));
  }
  if (!(grazing_angle >= 0.0 && grazing_angle < M_PI_4)) {
    throw std::invalid_argument("ModelConfig.grazing_angle: expected radians in [0, pi/4), got " +
                                std::to_string(grazing_angle));
  }
}

ModelInfo generate_model(const Brick& brick, const Eigen::Isometry3d& T_camera_brick,
                         const ModelConfig& config, Cloud& out) {
  config.validate();  // a free function has no construction to do it at; two comparisons
  const Eigen::Vector3d v = camera_in_brick(T_camera_brick);
  ModelInfo info;
  info.view_angle = view_angle(v);
  const double k = 4.0 * std::abs(info.view_angle) / M_PI;  // 4|beta+gamma|/pi, in [0, 2]

  // eq. (1): face 1, the top (face 3), and the end face on the camera's side (2 or 4).
  info.faces = {1, 3, info.view_angle > 0.0 ? 2 : 4};
  const double L = brick.length, W = brick.width, H = brick.height;

  // eq. (2), with st raised if needed to respect max_points.
  double st = config.base_interval;
  auto count = [&](double s) {
    auto n = [](double e, double i) { return static_cast<double>(samples(e, i)); };
    return n(L, s / (3.0 - k)) * n(H, s / (3.0 - k)) + n(L, s) * n(W, s) + n(W, s / (1.0 + k)) * n(H, s / (1.0 + k));
  };
  const double limit = config.max_points > 0 ? config.max_points : kMaxModelPoints;
  while (count(st) > limit) st *= 1.1;  // (from a micrometre grid, a few thousand steps at most)
  info.intervals = {st / (3.0 - k), st, st / (1.0 + k)};

  const double side_y = v.y() >= 0.0 ? W / 2 : -W / 2;  // face 1: the long side facing the camera
  const double top_z = v.z() >= 0.0 ? H / 2 : -H / 2;   // face 3
  const double end_x = v.x() >= 0.0 ? L / 2 : -L / 2;   // face 2 or 4
  // The thesis's face selection is a threshold (sec. 3.2); a face seen at a grazing angle has
  // no points in the cloud, and left in the model it biases the fit by several millimetres
  // along the brick (measured on the C++ tests' ray-cast frames), so it is left out.
  const double a = std::abs(info.view_angle);
  const double grazing = config.grazing_angle;
  out.clear();
  if (a < M_PI_2 - grazing) {
    info.grids[info.grid_count++] = sample_face(1, side_y, H, L, info.intervals[0], out);  // z, x
  } else {
    info.faces[0] = 0;
  }
  info.grids[info.grid_count++] = sample_face(2, top_z, L, W, info.intervals[1], out);  // x, y
  if (a > grazing) {
    info.grids[info.grid_count++] = sample_face(0, end_x, W, H, info.intervals[2], out);  // y, z
  } else {
    info.faces[2] = 0;
  }
  info.points = static_cast<int>(out.size());
  return info;
}

}  // namespace brickfit
