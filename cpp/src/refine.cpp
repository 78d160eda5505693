#include "brickfit/refine.hpp"

#include "brickfit/checks.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace brickfit {

void RefineConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("RefineConfig.") + name + ": expected a positive number, got " +
                                  std::to_string(v));
    }
  };
  if (max_iterations < 1) {
    throw std::invalid_argument("RefineConfig.max_iterations: expected >= 1, got " + std::to_string(max_iterations));
  }
  positive(step_tolerance, "step_tolerance");
  positive(cost_tolerance, "cost_tolerance");
  positive(depth_sigma_a, "depth_sigma_a");
  if (!(depth_sigma_b >= 0.0) || !std::isfinite(depth_sigma_b)) {
    throw std::invalid_argument("RefineConfig.depth_sigma_b: expected a number >= 0, got " +
                                std::to_string(depth_sigma_b));
  }
  positive(pixel_sigma, "pixel_sigma");
  positive(huber, "huber");
  positive(max_distance, "max_distance");
  positive(inlier_distance, "inlier_distance");
  if (max_edge_points < 0) {
    throw std::invalid_argument("RefineConfig.max_edge_points: expected >= 0, got " + std::to_string(max_edge_points));
  }
}

Eigen::Isometry3d perturb_in_brick_frame(const Eigen::Isometry3d& T, const Vector6d& delta) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.tail<3>();
  const double angle = w.norm();
  if (angle > 0.0) D.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  D.translation() = delta.head<3>();
  return T * D;
}

namespace {

using Corners2 = std::array<Eigen::Vector2d, 8>;

// The brick's corners projected at T and their centroid; false if one is not in front of the
// camera (1 mm).
bool project_corners(const Eigen::Isometry3d& T, const Eigen::Vector3d& half, const CameraIntrinsics& camera,
                     Corners2& uv, Eigen::Vector2d& centroid) {
  if (!project_box_corners(camera, half, T, 1e-3, uv)) return false;
  centroid.setZero();
  for (const auto& c : uv) centroid += c / 8.0;
  return true;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain over the 8 corners: the silhouette's vertices (corner indices),
// in order; returns their number.
int convex_hull(const Corners2& p, std::array<int, 17>& hull) {
  std::array<int, 8> order{{0, 1, 2, 3, 4, 5, 6, 7}};
  std::sort(order.begin(), order.end(), [&p](int a, int b) {
    return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && p[a].y() < p[b].y());
  });
  int k = 0;
  for (int i : order) {
    while (k >= 2 && cross(p[hull[k - 2]], p[hull[k - 1]], p[i]) <= 0.0) --k;
    hull[k++] = i;
  }
  for (int j = 6, lower = k + 1; j >= 0; --j) {
    const int i = order[j];
    while (k >= lower && cross(p[hull[k - 2]], p[hull[k - 1]], p[i]) <= 0.0) --k;
    hull[k++] = i;
  }
  return k - 1;  // the last vertex repeats the first
}

// The line through a and c as (nx, ny, c): n.b - c is the signed distance of b from it,
// positive on the side away from m.
Eigen::Vector3d line_of(const Eigen::Vector2d& a, const Eigen::Vector2d& c, const Eigen::Vector2d& m) {
  const Eigen::Vector2d e = c - a;
  const double length = e.norm();
  if (!(length > 1e-9)) return {0.0, 0.0, 0.0};
  Eigen::Vector2d n(e.y() / length, -e.x() / length);
  if (n.dot(m - a) > 0.0) n = -n;
  return {n.x(), n.y(), n.dot(a)};
}

double segment_distance(const Eigen::Vector2d& b, const Eigen::Vector2d& a, const Eigen::Vector2d& c) {
  const Eigen::Vector2d e = c - a;
  const double l2 = e.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((b - a).dot(e) / l2, 0.0, 1.0) : 0.0;
  return (b - (a + t * e)).norm();
}

double huber_weight(double normalised, double k) { return normalised > k ? k / normalised : 1.0; }
// The Huber cost of a residual of that many sigmas.
double huber_cost(double normalised, double k) {
  return normalised > k ? 2.0 * k * normalised - k * k : normalised * normalised;
}

// The normal equations, accumulated in their upper triangles (symmetric rank-1 updates).
struct Normal {
  Matrix6d H = Matrix6d::Zero();        // all terms (after finish())
  Vector6d g = Vector6d::Zero();
  Matrix6d H_depth = Matrix6d::Zero();  // the depth terms alone
  Matrix6d H_edge = Matrix6d::Zero();   // the silhouette terms alone
  double chi2 = 0.0;  // sum of weighted squares (the weights include the Huber's)
  double cost = 0.0;  // the Huber cost minimised
  double depth_sq = 0.0, edge_sq = 0.0;
  int depth_points = 0, edge_points = 0, rows = 0;
  int inliers = 0;             // points within inlier_distance of the box
  double inlier_sq = 0.0;
  bool failed = false;         // the outline could not be projected (a corner at or behind the camera)
};

// The depth terms at T: each point to the closest point of the faces facing the camera.
void add_depth_terms(const Cloud& scene, const Eigen::Isometry3d& T, const Eigen::Vector3d& half,
                     const RefineConfig& config, Normal& ne) {
  const Eigen::Isometry3d T_brick_camera = T.inverse();
  const Eigen::Vector3d camera_brick = T_brick_camera.translation();
  std::array<int, 3> visible{};  // per axis: the sign of the face seen, 0 if none
  for (int k = 0; k < 3; ++k) {
    if (std::abs(camera_brick[k]) > half[k]) visible[k] = camera_brick[k] > 0 ? 1 : -1;
  }
  const double max_sq = config.max_distance * config.max_distance;
  for (const auto& point : scene) {
    const Eigen::Vector3d p = point.getVector3fMap().cast<double>();
    const Eigen::Vector3d q = T_brick_camera * p;
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d closest = q;
    std::array<bool, 3> active{};
    for (int k = 0; k < 3; ++k) {
      if (!visible[k]) continue;
      Eigen::Vector3d c = q.cwiseMax(-half).cwiseMin(half);
      c[k] = visible[k] * half[k];
      const double d2 = (q - c).squaredNorm();
      if (d2 < best) {
        best = d2;
        closest = c;
        for (int j = 0; j < 3; ++j) active[j] = j == k || c[j] != q[j];
      }
    }
    const double sigma = config.depth_sigma_a + config.depth_sigma_b * (p.z() - 0.4) * (p.z() - 0.4);
    if (!(best <= max_sq)) {
      // Beyond reach: it pulls no more, but costs as much as a point at the limit, so that a
      // pose cannot lower its cost by leaving points out (a brick fitted too short).
      if (std::isfinite(best)) ne.cost += huber_cost(config.max_distance / sigma, config.huber);
      continue;
    }
    const double w = huber_weight(std::sqrt(best) / sigma, config.huber) / (sigma * sigma);
    ne.cost += huber_cost(std::sqrt(best) / sigma, config.huber);
    // q(delta) = Exp(-delta) q ~ q - v + q x w: rows J = [-e_j, s_j] of [-I, [q]x] for the
    // active axes, s_j the skew matrix's row j. Their rank-1 updates of the normal equations'
    // upper triangle written out: w at (j, j), -w s_j in row j's rotation columns, w s_j s_j^T
    // in the rotation block (the zeros of J left out).
    const double skew[3][3] = {{0, -q.z(), q.y()}, {q.z(), 0, -q.x()}, {-q.y(), q.x(), 0}};
    Matrix6d& H = ne.H_depth;
    for (int j = 0; j < 3; ++j) {
      if (!active[j]) continue;
      const double* sj = skew[j];
      const double r = q[j] - closest[j];
      const double wr = w * r;
      H(j, j) += w;
      for (int a = 0; a < 3; ++a) {
        const double ws = w * sj[a];
        H(j, 3 + a) -= ws;
        for (int b = a; b < 3; ++b) H(3 + a, 3 + b) += ws * sj[b];
        ne.g[3 + a] += wr * sj[a];
      }
      ne.g[j] -= wr;
      ne.chi2 += wr * r;
      ++ne.rows;
    }
    ne.depth_sq += best;
    ++ne.depth_points;
    if (best <= config.inlier_distance * config.inlier_distance) {
      ne.inlier_sq += best;
      ++ne.inliers;
    }
  }
}

// The silhouette terms at T: each outline pixel to the projected brick's outline.
void add_edge_terms(const std::vector<Eigen::Vector2f>& outline, const Eigen::Isometry3d& T,
                    const Eigen::Vector3d& half, const CameraIntrinsics& camera, const RefineConfig& config,
                    Normal& ne) {
  if (outline.empty() || !config.use_silhouette) return;
  Corners2 uv;
  Eigen::Vector2d m;
  // Without the outline the cost would drop: a pose that loses it is no solution.
  if (!project_corners(T, half, camera, uv, m)) {
    ne.failed = true;
    return;
  }
  std::array<int, 17> hull{};
  const int n = convex_hull(uv, hull);
  if (n < 3) {
    ne.failed = true;
    return;
  }
  // Each outline edge as a line n.b = c (n its outward unit normal) at T, and at T * Exp(h e_k)
  // for the numerical derivatives: lines[e][0] at T, lines[e][1 + k] perturbed.
  constexpr double h = 1e-6;
  std::array<std::array<Eigen::Vector3d, 7>, 16> lines;
  for (int e = 0; e < n; ++e) lines[e][0] = line_of(uv[hull[e]], uv[hull[e + 1]], m);
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d[k] = h;
    Corners2 uv_k;
    Eigen::Vector2d m_k;
    if (!project_corners(perturb_in_brick_frame(T, d), half, camera, uv_k, m_k)) {
      ne.failed = true;
      return;
    }
    for (int e = 0; e < n; ++e) lines[e][1 + k] = line_of(uv_k[hull[e]], uv_k[hull[e + 1]], m_k);
  }
  const double sigma = config.pixel_sigma;
  const int stride = config.max_edge_points > 0
                         ? std::max<int>(1, static_cast<int>((outline.size() + config.max_edge_points - 1) /
                                                             config.max_edge_points))
                         : 1;
  for (std::size_t s = 0; s < outline.size(); s += static_cast<std::size_t>(stride)) {
    const Eigen::Vector2d b = outline[s].cast<double>();
    int edge = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (int e = 0; e < n; ++e) {
      const double d = segment_distance(b, uv[hull[e]], uv[hull[e + 1]]);
      if (d < nearest) {
        nearest = d;
        edge = e;
      }
    }
    // An outline pixel's centre lies on average half a pixel inside the brick's edge.
    const auto& line = lines[edge];
    const double d0 = line[0].x() * b.x() + line[0].y() * b.y() - line[0].z();
    const double r = d0 + 0.5;
    Eigen::Matrix<double, 1, 6> J;
    for (int k = 0; k < 6; ++k) J(0, k) = (line[1 + k].x() * b.x() + line[1 + k].y() * b.y() - line[1 + k].z() - d0) / h;
    const double w = huber_weight(std::abs(r) / sigma, config.huber) / (sigma * sigma);
    ne.cost += huber_cost(std::abs(r) / sigma, config.huber);
    for (int a = 0; a < 6; ++a) {  // w J^T J into the upper triangle
      const double wa = w * J(0, a);
      for (int b = a; b < 6; ++b) ne.H_edge(a, b) += wa * J(0, b);
    }
    ne.g.noalias() += w * r * J.transpose();
    ne.chi2 += w * r * r;
    ne.edge_sq += r * r;
    ++ne.edge_points;
    ++ne.rows;
  }
}

Normal linearise(const Cloud& scene, const std::vector<Eigen::Vector2f>& outline, const Eigen::Isometry3d& T,
                 const Eigen::Vector3d& half, const CameraIntrinsics& camera, const RefineConfig& config) {
  Normal ne;
  add_depth_terms(scene, T, half, config, ne);
  add_edge_terms(outline, T, half, camera, config, ne);
  ne.H_depth = ne.H_depth.selfadjointView<Eigen::Upper>();
  ne.H_edge = ne.H_edge.selfadjointView<Eigen::Upper>();
  ne.H = ne.H_depth + ne.H_edge;
  return ne;
}

// The inverse of a symmetric positive semi-definite matrix, its eigenvalues floored.
Matrix6d floored_inverse(const Matrix6d& H) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H);
  const Vector6d values = eig.eigenvalues();
  const double floor = std::max(1e-12, 1e-15 * values.cwiseAbs().maxCoeff());
  const Vector6d inverse = values.cwiseMax(floor).cwiseInverse();
  return eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

RefineResult refine_pose(const Cloud& scene_camera, const std::vector<Eigen::Vector2f>& outline_px,
                         const Brick& brick, const CameraIntrinsics& camera,
                         const Eigen::Isometry3d& T_camera_brick_guess, const RefineConfig& config) {
  RefineResult result;
  result.T_camera_brick = T_camera_brick_guess;
  if (!transform_in_range(T_camera_brick_guess) || !points_in_range(scene_camera)) {
    return result;  // not ok: the guess returned
  }
  for (const auto& q : outline_px) {
    if (!(std::abs(q.x()) <= kMaxCoordinate && std::abs(q.y()) <= kMaxCoordinate)) return result;
  }
  const Eigen::Vector3d half(0.5 * brick.length, 0.5 * brick.width, 0.5 * brick.height);
  Eigen::Isometry3d T = T_camera_brick_guess;
  Normal ne = linearise(scene_camera, outline_px, T, half, camera, config);
  if (ne.rows < 6 || ne.failed) return result;
  // Gauss-Newton on the Huber cost, each step halved until the cost does not rise (the
  // closest faces and outline edges are re-chosen at every pose, so the cost is piecewise).
  while (result.iterations < config.max_iterations) {
    const Eigen::LDLT<Matrix6d> solver(ne.H + 1e-9 * Matrix6d::Identity());
    Vector6d step = -solver.solve(ne.g);
    if (solver.info() != Eigen::Success || !step.allFinite()) return result;
    // From a registered pose the solution is millimetres away; cap a wild step.
    const double t = step.head<3>().norm(), a = step.tail<3>().norm();
    step *= std::min({1.0, 0.02 / std::max(t, 1e-12), 0.05 / std::max(a, 1e-12)});
    const bool small_step = step.head<3>().norm() < 50 * config.step_tolerance &&
                            step.tail<3>().norm() < 50 * config.step_tolerance;
    Normal next;
    Eigen::Isometry3d T_next;
    bool descended = false;
    for (int halving = 0; halving < 6; ++halving) {
      T_next = perturb_in_brick_frame(T, step);
      next = linearise(scene_camera, outline_px, T_next, half, camera, config);
      descended = next.rows >= 6 && !next.failed && next.cost <= ne.cost;
      if (descended) break;
      step *= 0.5;
    }
    ++result.iterations;
    if (!descended) {
      // No step along the Gauss-Newton direction lowers the cost: a minimum if that direction
      // was short (within 50 step tolerances: 5 mm, 5 mrad), else a kink the solver is stuck at.
      result.converged = small_step;
      break;
    }
    const double decrease = ne.cost - next.cost;
    T = T_next;
    ne = next;
    if ((step.head<3>().norm() < config.step_tolerance && step.tail<3>().norm() < config.step_tolerance) ||
        decrease <= config.cost_tolerance * ne.cost) {
      result.converged = true;
      break;
    }
  }
  const double dof = std::max(1, ne.rows - 6);
  const double scale = std::max(1.0, ne.chi2 / dof);
  result.covariance = scale * floored_inverse(ne.H);
  result.depth_only_sigma = (scale * floored_inverse(ne.H_depth)).diagonal().cwiseSqrt();
  result.depth_points = ne.depth_points;
  result.inlier_ratio = scene_camera.empty() ? 0.0 : static_cast<double>(ne.inliers) / scene_camera.size();
  result.inlier_rms = ne.inliers ? std::sqrt(ne.inlier_sq / ne.inliers) : std::numeric_limits<double>::infinity();
  result.edge_points = ne.edge_points;
  result.depth_rms = ne.depth_points ? std::sqrt(ne.depth_sq / ne.depth_points) : 0.0;
  result.edge_rms = ne.edge_points ? std::sqrt(ne.edge_sq / ne.edge_points) : 0.0;
  const Eigen::Quaterniond q(T.linear());
  T.linear() = q.normalized().toRotationMatrix();
  result.T_camera_brick = T;
  result.ok = T.matrix().allFinite() && result.covariance.allFinite();
  return result;
}

}  // namespace brickfit
