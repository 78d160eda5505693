// The simulated depth noise (depth_noise.hpp): the incidence angle on planes, each part of the
// model on its own against its formula, and bad input refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "brickfit/depth_noise.hpp"

using namespace brickfit;

namespace {
constexpr int kH = 60, kW = 80;
constexpr double kF = 70.0, kCx = 39.5, kCy = 29.5;

std::vector<double> plane(double z) { return std::vector<double>(kH * kW, z); }

std::vector<float> noisy(const DepthNoiseModel& m, const std::vector<double>& depth, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  std::vector<double> su(depth.size()), sv(depth.size()), sa(depth.size()), work(2 * depth.size());
  for (std::size_t k = 0; k < depth.size(); ++k) su[k] = normal(gen), sv[k] = normal(gen), sa[k] = normal(gen);
  std::vector<float> out(depth.size());
  apply_depth_noise(m, depth.data(), kH, kW, kF, kF, kCx, kCy, su.data(), sv.data(), sa.data(), work.data(),
                    out.data());
  return out;
}
}  // namespace

TEST(DepthNoise, IncidenceOnAFrontoParallelPlaneIsTheRaysAngleToTheAxis) {
  const auto z = plane(1.5);
  std::vector<double> theta(z.size());
  incidence_angle(z.data(), kH, kW, kF, kF, kCx, kCy, theta.data());
  for (int i = 0; i < kH; i += 7) {
    for (int j = 0; j < kW; j += 9) {
      const double u = (j - kCx) / kF, v = (i - kCy) / kF;
      EXPECT_NEAR(theta[i * kW + j], std::acos(1.0 / std::sqrt(u * u + v * v + 1.0)), 1e-9) << i << ", " << j;
    }
  }
}

TEST(DepthNoise, IncidenceOnASlantedPlaneIsItsSlant) {
  // the plane Z = 1 + 0.5 X, its normal (-0.5, 0, 1): any two of its points differ along it, so
  // the differences give its normal exactly; theta is the ray's angle to it
  std::vector<double> z(kH * kW), theta(kH * kW);
  for (int i = 0; i < kH; ++i)
    for (int j = 0; j < kW; ++j) z[i * kW + j] = 1.0 / (1.0 - 0.5 * (j - kCx) / kF);
  incidence_angle(z.data(), kH, kW, kF, kF, kCx, kCy, theta.data());
  for (int i = 0; i < kH; i += 11) {
    for (int j = 0; j < kW; j += 13) {
      const double u = (j - kCx) / kF, v = (i - kCy) / kF;
      const double expected = std::acos((1.0 - 0.5 * u) / (std::sqrt(1.25) * std::sqrt(u * u + v * v + 1.0)));
      EXPECT_NEAR(theta[i * kW + j], expected, 1e-9) << i << ", " << j;
    }
  }
}

TEST(DepthNoise, WithEveryPartOffOnlyTheRangesCut) {
  DepthNoiseModel m;
  m.axial = m.lateral = m.quantise = false;
  std::vector<double> z = plane(2.0);
  z[0] = 0.3, z[1] = 5.0, z[2] = std::nan(""), z[3] = INFINITY, z[4] = -1.0, z[5] = 0.0;
  const auto out = noisy(m, z, 1);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(out[k], 0.0f) << k;
  // beside a hole the surface seems to fall away at a grazing angle (the incidence cut-off
  // takes those pixels too): the rows from the third on are whole
  for (std::size_t k = 2 * kW; k < z.size(); ++k) ASSERT_EQ(out[k], 2.0f) << k;
}

TEST(DepthNoise, QuantisationGivesWholeDisparitySteps) {
  DepthNoiseModel m;
  m.axial = m.lateral = false;
  std::vector<double> z(kH * kW);
  for (std::size_t k = 0; k < z.size(); ++k) z[k] = 0.6 + 3.5 * k / z.size();
  const auto out = noisy(m, z, 2);
  const double fb = kF * m.baseline;
  for (std::size_t k = 0; k < z.size(); k += 13) {
    const double steps = fb / out[k] / m.disparity_step;
    EXPECT_NEAR(steps, std::round(steps), 1e-4);
    EXPECT_LE(std::abs(fb / z[k] - fb / out[k]), m.disparity_step / 2 + 1e-6);
  }
}

TEST(DepthNoise, AxialNoiseHasTheModelsSpreadOnAFrontoParallelPlane) {
  DepthNoiseModel m;
  m.lateral = m.quantise = false;
  const double z0 = 2.5;
  const auto out = noisy(m, plane(z0), 3);
  // near the centre theta is small: sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 (the theta term < 1e-6 m)
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int i = 10; i < kH - 10; ++i)
    for (int j = 10; j < kW - 10; ++j) {
      const double d = out[i * kW + j] - z0;
      sum += d, sum2 += d * d, ++n;
    }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  const double expected = 0.0012 + 0.0019 * (z0 - 0.4) * (z0 - 0.4);
  EXPECT_NEAR(sd, expected, 0.05 * expected);
  EXPECT_NEAR(mean, 0.0, 4.0 * expected / std::sqrt(n));
}

TEST(DepthNoise, LateralJitterTakesANearbyPixelsDepth) {
  DepthNoiseModel m;
  m.axial = m.quantise = false;
  std::vector<double> z(kH * kW);
  for (int i = 0; i < kH; ++i)
    for (int j = 0; j < kW; ++j) z[i * kW + j] = j < kW / 2 ? 1.0 : 2.0;  // a step between columns 39 and 40
  const auto out = noisy(m, z, 4);
  int moved = 0;
  for (int i = 0; i < kH; ++i) {
    EXPECT_EQ(out[i * kW + 5], 1.0f);  // far from the step: the same depth either way
    moved += out[i * kW + 39] == 2.0f;
  }
  // beside the step the surface seems to fall away at a grazing angle: sigma_l is ~2 px there
  // (0.8 px face-on) and the incidence cut-off takes some pixels; of the rest, a share take the
  // far side's depth
  EXPECT_GT(moved, 5);
  EXPECT_LT(moved, 40);
}

TEST(DepthNoise, BadInputIsRefusedNamingIt) {
  DepthNoiseModel m;
  std::vector<double> z = plane(1.0), work(2 * z.size()), theta(z.size());
  std::vector<float> out(z.size());
  EXPECT_THROW(apply_depth_noise(m, z.data(), kH, kW, kF, kF, kCx, kCy, nullptr, nullptr, nullptr, work.data(),
                                 out.data()),
               std::invalid_argument);
  EXPECT_THROW(incidence_angle(z.data(), 1, kW, kF, kF, kCx, kCy, theta.data()), std::invalid_argument);
  m.min_range = 5.0;
  try {
    m.validate();
    FAIL() << "min_range > max_range accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_range"), std::string::npos);
  }
}
