// The Kinect-like depth noise, per pixel (docs/bricks_and_sensor.md). Every operation is the
// Python reference's (python/brickfit/sim/noise.py), in its order, in double precision, so
// that the same draws give the same image (tests/test_noise.py compares them).
#include "brickfit/depth_noise.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace brickfit {

namespace {
constexpr double kHalfPi = 1.5707963267948966;  // numpy's pi / 2

void require_positive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string(name) + ": expected a positive finite number, got " +
                                std::to_string(value));
  }
}
}  // namespace

void DepthNoiseModel::validate() const {
  require_positive(baseline, "baseline");
  require_positive(disparity_step, "disparity_step");
  require_positive(min_range, "min_range");
  require_positive(max_range, "max_range");
  require_positive(max_incidence, "max_incidence");
  if (!(min_range < max_range)) {
    throw std::invalid_argument("min_range, max_range: expected min_range < max_range, got " +
                                std::to_string(min_range) + ", " + std::to_string(max_range));
  }
  if (!(max_incidence <= kHalfPi)) {
    throw std::invalid_argument("max_incidence: expected at most pi/2 rad, got " + std::to_string(max_incidence));
  }
}

void incidence_angle(const double* z, int h, int w, double fx, double fy, double cx, double cy,
                     double* theta) {
  if (h < 2 || w < 2) {
    throw std::invalid_argument("depth: expected an image of at least 2 x 2 pixels, got " + std::to_string(h) +
                                " x " + std::to_string(w));
  }
  require_positive(fx, "fx");
  require_positive(fy, "fy");
  std::vector<double> u(static_cast<std::size_t>(w)), v(static_cast<std::size_t>(h));
  for (int j = 0; j < w; ++j) u[j] = (static_cast<double>(j) - cx) / fx;
  for (int i = 0; i < h; ++i) v[i] = (static_cast<double>(i) - cy) / fy;
  const auto at = [&](int i, int j) { return static_cast<std::ptrdiff_t>(i) * w + j; };
  for (int i = 0; i < h; ++i) {
    const int i0 = i == 0 ? 0 : i - 1, i1 = i == h - 1 ? h - 1 : i + 1;  // one-sided at the borders
    const bool row_inside = i0 != i && i1 != i;
    for (int j = 0; j < w; ++j) {
      const int j0 = j == 0 ? 0 : j - 1, j1 = j == w - 1 ? w - 1 : j + 1;
      const bool col_inside = j0 != j && j1 != j;
      // the points P = z (u, v, 1); du along the row (columns), dv along the column (rows)
      const double za = z[at(i, j0)], zb = z[at(i, j1)];
      double dux = zb * u[j1] - za * u[j0], duy = zb * v[i] - za * v[i], duz = zb - za;
      if (col_inside) dux *= 0.5, duy *= 0.5, duz *= 0.5;
      const double zc = z[at(i0, j)], zd = z[at(i1, j)];
      double dvx = zd * u[j] - zc * u[j], dvy = zd * v[i1] - zc * v[i0], dvz = zd - zc;
      if (row_inside) dvx *= 0.5, dvy *= 0.5, dvz *= 0.5;
      // n = du x dv (numpy.cross's order)
      const double n0 = duy * dvz - duz * dvy;
      const double n1 = duz * dvx - dux * dvz;
      const double n2 = dux * dvy - duy * dvx;
      const double n_norm = std::sqrt((n0 * n0 + n1 * n1) + n2 * n2);
      const double ray_norm = std::sqrt((u[j] * u[j] + v[i] * v[i]) + 1.0);
      double denom = n_norm * ray_norm;
      denom = denom < 1e-12 ? 1e-12 : denom;
      double c = std::fabs((n0 * u[j] + n1 * v[i]) + n2) / denom;
      c = c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c);  // NaN stays NaN (as numpy.clip)
      theta[at(i, j)] = n_norm > 0.0 ? std::acos(c) : 0.0;
    }
  }
}

void apply_depth_noise(const DepthNoiseModel& model, const double* depth, int h, int w, double fx,
                       double fy, double cx, double cy, const double* shift_u, const double* shift_v,
                       const double* axial, double* work, float* out) {
  model.validate();
  if ((model.lateral && (shift_u == nullptr || shift_v == nullptr)) || (model.axial && axial == nullptr)) {
    throw std::invalid_argument("draws: expected the lateral and axial draws the model uses, got a null pointer");
  }
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(h) * w;
  double* zero_filled = work;  // the depth with no data as 0 (the incidence angle's input)
  double* theta = work + n;
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double z = depth[k];
    zero_filled[k] = std::isfinite(z) && z > 0.0 ? z : 0.0;
  }
  incidence_angle(zero_filled, h, w, fx, fy, cx, cy, theta);
  const double theta_max = kHalfPi - 1e-3;
  for (std::ptrdiff_t k = 0; k < n; ++k) theta[k] = theta[k] < 0.0 ? 0.0 : (theta[k] > theta_max ? theta_max : theta[k]);
  const double fb = fx * model.baseline;
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < w; ++j) {
      const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * w + j;
      double z = depth[k], th = theta[k];
      if (model.lateral) {
        // sigma_l = 0.8 + 0.035 theta / (pi/2 - theta); the pixel takes the (rounded, clipped)
        // shifted pixel's depth, validity and angle
        const double sigma_l = 0.8 + (0.035 * th) / (kHalfPi - th);
        // the shifts clamped to the image's size before the cast (a NaN, infinite or huge
        // draw would make it undefined; a valid one is never changed: the index is clipped after)
        const double reach = static_cast<double>(w) + static_cast<double>(h);
        const double du = std::fmin(std::fmax(std::nearbyint(shift_u[k] * sigma_l), -reach), reach);
        const double dv = std::fmin(std::fmax(std::nearbyint(shift_v[k] * sigma_l), -reach), reach);
        std::int64_t uu = static_cast<std::int64_t>(du) + j;
        std::int64_t vv = static_cast<std::int64_t>(dv) + i;
        uu = uu < 0 ? 0 : (uu > w - 1 ? w - 1 : uu);
        vv = vv < 0 ? 0 : (vv > h - 1 ? h - 1 : vv);
        const std::ptrdiff_t source = static_cast<std::ptrdiff_t>(vv * w + uu);
        z = depth[source];
        th = theta[source];
      }
      const bool ok = std::isfinite(z) && z > 0.0;
      if (model.axial) {
        // sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2
        const double zc = ok ? z : 1.0;
        double sigma_z = zc - 0.4;
        sigma_z = 0.0012 + 0.0019 * (sigma_z * sigma_z);
        const double slant = kHalfPi - th;
        const double a = ((0.0001 / std::sqrt(zc)) * (th * th)) / (slant * slant);
        z = z + axial[k] * (sigma_z + a);
      }
      if (model.quantise) {
        // disparity = f b / z, rounded to the step (at least one step); z = f b / disparity
        double disparity = (z > 0.0 && ok) ? z : 1.0;
        disparity = std::nearbyint((fb / disparity) / model.disparity_step);
        disparity = disparity < 1.0 ? 1.0 : disparity;
        z = fb / (disparity * model.disparity_step);
      }
      const bool keep = z >= model.min_range && ok && z <= model.max_range && th <= model.max_incidence;
      out[k] = static_cast<float>(keep ? z : 0.0);
    }
  }
}

}  // namespace brickfit
