#include "brickfit/multi_target.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

#include "brickfit/pose.hpp"
#include "brickfit/union_find.hpp"

namespace brickfit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kWhole = 0.95;  // of the silhouette inside the image: a brick wholly in view

double deg(double d) { return d * M_PI / 180.0; }

// numpy's (and Python's) a % b: the remainder with the sign of b.
double floored_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

Eigen::Isometry3d box_of(const Eigen::Matrix<double, 8, 1>& x) { return planar_transform(x[0], x[1], x[2], x[3]); }

// One connected group's pairs (c: n x m, finite or >= kInfeasible), Kuhn-Munkres with potentials.
std::vector<std::pair<int, int>> hungarian(const Eigen::MatrixXd& c) {
  const bool transposed = c.rows() > c.cols();
  const Eigen::MatrixXd a = (transposed ? Eigen::MatrixXd(c.transpose()) : c).cwiseMin(kInfeasible);
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());  // n <= m
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0), v(static_cast<std::size_t>(m + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(m + 1), 0), way(static_cast<std::size_t>(m + 1), 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(m + 1), kInf);
    std::vector<char> used(static_cast<std::size_t>(m + 1), 0);
    while (true) {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        const auto J = static_cast<std::size_t>(j);
        if (used[J]) continue;
        const double cur = a(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[J];
        if (cur < minv[J]) {
          minv[J] = cur;
          way[J] = j0;
        }
        if (minv[J] < delta) {  // the first least one
          delta = minv[J];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        const auto J = static_cast<std::size_t>(j);
        if (used[J]) {
          u[static_cast<std::size_t>(p[J])] += delta;
          v[J] -= delta;
        } else {
          minv[J] -= delta;
        }
      }
      if (j1 == 0) {  // every free column's reduced cost not finite: costs too large to subtract
        throw std::invalid_argument("cost: expected costs whose differences are finite (|cost| well under 1e300)");
      }
      j0 = j1;
      if (p[static_cast<std::size_t>(j0)] == 0) break;
    }
    while (j0) {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (int j = 1; j <= m; ++j) {
    const int r = p[static_cast<std::size_t>(j)];
    if (r && a(r - 1, j - 1) < kInfeasible) pairs.emplace_back(transposed ? j - 1 : r - 1, transposed ? r - 1 : j - 1);
  }
  return pairs;
}

}  // namespace

std::vector<std::pair<int, int>> linear_sum_assignment(const std::vector<double>& cost, int rows, int cols) {
  if (rows < 0 || cols < 0 || cost.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    throw std::invalid_argument("cost: expected rows x cols values, got " + std::to_string(cost.size()));
  }
  for (const double c : cost) {
    if (!((std::isfinite(c) && c > -kInfeasible) || c >= kInfeasible)) {  // (bounded: no difference overflows)
      throw std::invalid_argument("cost: expected finite costs above -INFEASIBLE (or >= INFEASIBLE for forbidden pairs)");
    }
  }
  auto at = [&](int i, int j) { return cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)]; };
  // The rows and columns that feasible pairs join fall into groups with no feasible pair
  // between them (a stockpile's colours, its far-apart bricks): the most pairs at the least
  // cost is each group's own, so each is solved alone (most are one track and one detection).
  std::vector<std::int32_t> parent(static_cast<std::size_t>(rows + cols));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int k) { return root_of(parent, k); };
  std::vector<char> row_used(static_cast<std::size_t>(rows), 0), col_used(static_cast<std::size_t>(cols), 0);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      if (!(at(i, j) < kInfeasible)) continue;
      row_used[static_cast<std::size_t>(i)] = col_used[static_cast<std::size_t>(j)] = 1;
      join(parent, i, rows + j);
    }
  }
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> groups;
  for (int i = 0; i < rows; ++i) {
    if (row_used[static_cast<std::size_t>(i)]) groups[root(i)].first.push_back(i);
  }
  for (int j = 0; j < cols; ++j) {
    if (col_used[static_cast<std::size_t>(j)]) groups[root(rows + j)].second.push_back(j);
  }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [key, group] : groups) {
    const auto& [rs, cs] = group;
    if (rs.size() == 1 && cs.size() == 1) {
      pairs.emplace_back(rs[0], cs[0]);
      continue;
    }
    Eigen::MatrixXd block(static_cast<Eigen::Index>(rs.size()), static_cast<Eigen::Index>(cs.size()));
    for (std::size_t r = 0; r < rs.size(); ++r) {
      for (std::size_t k = 0; k < cs.size(); ++k) block(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = at(rs[r], cs[k]);
    }
    for (const auto& [r, k] : hungarian(block)) pairs.emplace_back(rs[static_cast<std::size_t>(r)], cs[static_cast<std::size_t>(k)]);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

double mahalanobis3(const Eigen::Matrix3d& S, const Eigen::Vector3d& r) {
  const double d0 = S(0, 0);
  if (!(d0 > 0.0)) return kInf;  // not positive definite: no pair (the gate's verdict)
  const double l00 = std::sqrt(d0);
  const double l10 = S(1, 0) / l00, l20 = S(2, 0) / l00;
  const double d1 = S(1, 1) - l10 * l10;
  if (!(d1 > 0.0)) return kInf;
  const double l11 = std::sqrt(d1);
  const double l21 = (S(2, 1) - l20 * l10) / l11;
  const double d2 = S(2, 2) - l20 * l20 - l21 * l21;
  if (!(d2 > 0.0)) return kInf;
  const double l22 = std::sqrt(d2);
  const double y0 = r[0] / l00;
  const double y1 = (r[1] - l10 * y0) / l11;
  const double y2 = (r[2] - l20 * y0 - l21 * y1) / l22;
  return y0 * y0 + y1 * y1 + y2 * y2;
}

bool boxes_overlap(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b, const Eigen::Vector3d& size, double share) {
  const double L = size.x(), W = size.y(), H = size.z();
  const Eigen::Vector3d d = T_b.translation() - T_a.translation();
  if (d.squaredNorm() >= L * L + W * W + (0.5 * H) * (0.5 * H)) {
    return false;  // (then either the heights differ by half a brick or the footprints miss)
  }
  double best = 0.0;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Isometry3d& T1 = k == 0 ? T_a : T_b;
    const Eigen::Isometry3d& T2 = k == 0 ? T_b : T_a;
    const Eigen::Vector3d rel = T1.linear().transpose() * (T2.translation() - T1.translation());
    if (std::abs(rel.z()) >= 0.5 * H) return false;
    best = std::max(best, std::max(0.0, 1.0 - std::abs(rel.x()) / L) * std::max(0.0, 1.0 - std::abs(rel.y()) / W));
  }
  return best > share;
}

void MultiTargetConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !(v < 1e6)) {
      throw std::invalid_argument(std::string("MultiTargetConfig.") + name + ": expected a positive finite number, got " +
                                  std::to_string(v));
    }
  };
  positive(gate, "gate");
  positive(gate_floor, "gate_floor");
  positive(yaw_gate, "yaw_gate");
  positive(fuse_gate, "fuse_gate");
  positive(coast_s, "coast_s");
  positive(process_noise, "process_noise");
  positive(max_position_sigma, "max_position_sigma");
  positive(max_yaw_sigma, "max_yaw_sigma");
  if (birth_frames < 1) throw std::invalid_argument("MultiTargetConfig.birth_frames: expected >= 1, got " + std::to_string(birth_frames));
  if (reinit_after < 1) throw std::invalid_argument("MultiTargetConfig.reinit_after: expected >= 1, got " + std::to_string(reinit_after));
  if (!(occluded_below >= 0.0 && occluded_below <= 1.0)) {
    throw std::invalid_argument("MultiTargetConfig.occluded_below: expected a share in [0, 1], got " + std::to_string(occluded_below));
  }
}

MultiTargetTracker::MultiTargetTracker(std::vector<Eigen::Vector3d> sizes, const MultiTargetConfig& config)
    : sizes_(std::move(sizes)), cfg_(config) {
  config.validate();
  if (sizes_.empty()) throw std::invalid_argument("sizes: expected one (length, width, height) per colour, got none");
  for (const auto& s : sizes_) {
    if (!(s.minCoeff() > 0.0) || !s.allFinite()) throw std::invalid_argument("sizes: expected positive finite brick sizes");
  }
}

void MultiTargetTracker::reset() {
  states_.clear();
  next_id_ = 0;
}

MultiTargetTracker::Filter MultiTargetTracker::start(const Measurement& zR) const {
  Filter f;
  f.x.head<4>() = zR.first;
  f.P.topLeftCorner<4, 4>() = zR.second;
  if (!cfg_.static_motion) {
    f.P.bottomRightCorner<4, 4>().diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.05 * 0.05, deg(5.0) * deg(5.0);
  }
  return f;
}

void MultiTargetTracker::predict(Filter& f, double dt) const {
  if (dt <= 0.0) return;
  const double q2 = cfg_.process_noise * cfg_.process_noise;
  if (cfg_.static_motion) {
    for (int k = 0; k < 4; ++k) f.P(k, k) += q2 * dt;
    return;
  }
  Eigen::Matrix<double, 8, 8> F = Eigen::Matrix<double, 8, 8>::Identity();
  F.topRightCorner<4, 4>() = dt * Eigen::Matrix4d::Identity();
  f.x = F * f.x;
  Eigen::Matrix<double, 8, 8> Q = Eigen::Matrix<double, 8, 8>::Zero();
  Q.topLeftCorner<4, 4>() = q2 * dt * dt * dt / 3 * Eigen::Matrix4d::Identity();
  Q.topRightCorner<4, 4>() = Q.bottomLeftCorner<4, 4>() = q2 * dt * dt / 2 * Eigen::Matrix4d::Identity();
  Q.bottomRightCorner<4, 4>() = q2 * dt * Eigen::Matrix4d::Identity();
  f.P = F * f.P * F.transpose() + Q;
}

Eigen::Vector4d MultiTargetTracker::residual(const Filter& f, const Eigen::Vector4d& z) {
  Eigen::Vector4d r = z - f.x.head<4>();
  r[3] = floored_mod(r[3] + M_PI / 2, M_PI) - M_PI / 2;
  return r;
}

void MultiTargetTracker::update(Filter& f, const Measurement& zR) {
  const Eigen::Vector4d r = residual(f, zR.first);
  const Eigen::Matrix4d S = f.P.topLeftCorner<4, 4>() + zR.second;
  const Eigen::Matrix<double, 8, 4> K = S.partialPivLu().solve(f.P.topRows<4>()).transpose();
  f.x += K * r;
  f.P -= K * f.P.topRows<4>();
  f.P = 0.5 * (f.P + f.P.transpose()).eval();
}

// [x, y, z, yaw] in the world and its covariance, from a detection's brick-frame one. yaw:
// the track's, for a detection that leaves a direction free (a part of a brick): its free
// direction is taken along the track's axes, not its own (a part's yaw is the least sure of its
// angles, and a free direction turned by a few degrees would pull the track across).
MultiTargetTracker::Measurement MultiTargetTracker::measurement(const TargetDetection& d, const double* yaw) {
  const Matrix6d& cov = d.covariance;
  const Eigen::Isometry3d& T = d.T_world_brick;
  Eigen::Vector4d z;
  z << T.translation(), planar_yaw(T);
  const bool own = yaw == nullptr || d.constrained;
  const Eigen::Matrix3d R_wb = own ? Eigen::Matrix3d(T.linear()) : Eigen::Matrix3d(planar_transform(0, 0, 0, *yaw).linear());
  Eigen::Matrix4d R = Eigen::Matrix4d::Zero();
  R.topLeftCorner<3, 3>() = R_wb * cov.topLeftCorner<3, 3>() * R_wb.transpose() + Eigen::Matrix3d::Identity() * 1e-6;
  R(3, 3) = cov(5, 5) + deg(0.2) * deg(0.2);
  if (!own) R(3, 3) = std::max(R(3, 3), deg(10.0) * deg(10.0));
  return {z, R};
}

// A constrained detection of a whole brick in view (not truncated, not occluded).
bool MultiTargetTracker::whole(const TargetDetection& d) const {
  return d.constrained && d.in_image_fraction >= kWhole && d.visible_fraction >= cfg_.occluded_below;
}

void MultiTargetTracker::predict(double dt) {
  for (auto& s : states_) {
    predict(s.filter, dt);
    s.detection_index = -1;
    s.fused = false;
  }
}

std::vector<std::vector<double>> MultiTargetTracker::prior_yaws() const {
  std::vector<std::vector<double>> out(sizes_.size());
  // a track's yaw settles a part's tiling only once a detection that fixed its direction went
  // in (one born of ambiguous parts would keep its own guess alive)
  for (const auto& s : states_) {
    if (s.id >= 0 && s.constrained_seen) out[static_cast<std::size_t>(s.colour)].push_back(s.filter.x[3]);
  }
  return out;
}

void MultiTargetTracker::associate(const std::vector<TargetDetection>& detections, double stamp) {
  for (const auto& d : detections) {
    if (d.colour < 0 || static_cast<std::size_t>(d.colour) >= sizes_.size()) {
      throw std::invalid_argument("detections: expected colours in [0, " + std::to_string(sizes_.size()) + "), got " +
                                  std::to_string(d.colour));
    }
  }
  const int S = static_cast<int>(states_.size()), D = static_cast<int>(detections.size());
  std::vector<Measurement> measured;
  measured.reserve(detections.size());
  for (const auto& d : detections) measured.push_back(measurement(d, nullptr));
  std::vector<double> cost(static_cast<std::size_t>(S) * static_cast<std::size_t>(D), kInfeasible);
  std::map<std::pair<int, int>, Measurement> pair_measured;
  const Eigen::Matrix3d floor = Eigen::Matrix3d::Identity() * cfg_.gate_floor * cfg_.gate_floor;
  const double gate2 = cfg_.gate * cfg_.gate;
  for (int i = 0; i < S; ++i) {
    State& s = states_[static_cast<std::size_t>(i)];
    const double tr_s = s.filter.P.topLeftCorner<3, 3>().trace();
    for (int j = 0; j < D; ++j) {
      const TargetDetection& d = detections[static_cast<std::size_t>(j)];
      if (d.colour != s.colour) continue;
      // A pair whose position residual r passes the gate has r' S^-1 r <= gate^2, so |r|^2 <=
      // gate^2 trace(S) (S's largest eigenvalue is at most its trace; trace(R) does not depend
      // on the yaw R is turned by): the pairs beyond that are left out before any solve.
      const Measurement& m0 = measured[static_cast<std::size_t>(j)];
      const double r2 = (s.filter.x.head<3>() - m0.first.head<3>()).squaredNorm();
      if (!(r2 <= gate2 * (tr_s + m0.second.topLeftCorner<3, 3>().trace() + 3 * cfg_.gate_floor * cfg_.gate_floor))) continue;
      const double yaw = s.filter.x[3];
      const Measurement zR = d.constrained ? m0 : measurement(d, &yaw);
      pair_measured[{i, j}] = zR;
      const Eigen::Vector4d r = residual(s.filter, zR.first);
      if (std::abs(r[3]) > cfg_.yaw_gate) continue;
      const double d2 = mahalanobis3(s.filter.P.topLeftCorner<3, 3>() + zR.second.topLeftCorner<3, 3>() + floor, r.head<3>());
      if (!(d2 <= gate2)) continue;  // (infinite for a covariance not positive definite: no pair)
      // a detection goes to a born track before a tentative one
      cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(D) + static_cast<std::size_t>(j)] = d2 + (s.id >= 0 ? 0.0 : gate2);
    }
  }
  std::vector<char> matched(static_cast<std::size_t>(D), 0);
  for (const auto& [i, j] : linear_sum_assignment(cost, S, D)) {
    State& s = states_[static_cast<std::size_t>(i)];
    const TargetDetection& d = detections[static_cast<std::size_t>(j)];
    const Measurement& zR = pair_measured.at({i, j});  // (a pair the assignment takes passed the gate)
    // the thesis's matching step (eq. 7-11) for a brick that stays put: a detection far from a
    // settled track, by both their covariances (no floor), is an outlier and left out; as many
    // in a row as reinit_after say the track is what was wrong: it restarts
    const Eigen::Vector4d r = residual(s.filter, zR.first);
    const Eigen::Matrix4d Sm = s.filter.P.topLeftCorner<4, 4>() + zR.second;
    s.fused = true;
    if (s.id >= 0 && r.dot(Sm.partialPivLu().solve(r)) > cfg_.fuse_gate * cfg_.fuse_gate) {
      s.outliers += 1;
      if (s.outliers < cfg_.reinit_after) {
        s.fused = false;  // seen (its identity kept), not trusted this frame
      } else {
        // restarted from it: the thesis's re-initialisation, after reinit_after detections in
        // a row agreed with one another and not with the track; trusted again once a
        // constrained one goes in (below: this one, if it is)
        s.filter = start(zR);
        s.outliers = 0;
        s.constrained_seen = false;
      }
    } else {
      s.outliers = 0;
      update(s.filter, zR);
    }
    if (s.fused && d.constrained && (!s.needs_whole || whole(d))) {
      s.constrained_seen = true;
      s.needs_whole = false;
    }
    s.displaced = 0;
    s.hits += 1;
    s.last_seen = stamp;
    s.detection_index = j;
    s.detection = d;
    s.rotation_var = {d.covariance(3, 3), d.covariance(4, 4)};
    matched[static_cast<std::size_t>(j)] = 1;
  }
  std::vector<State> kept;
  for (auto& s : states_) {
    if (s.detection_index < 0 && (s.id < 0 || stamp - s.last_seen > cfg_.coast_s)) continue;  // a tentative track missed, or a born one unseen too long
    kept.push_back(std::move(s));
  }
  // births: detections that no track took and that no track of their colour already covers
  std::vector<Eigen::Isometry3d> boxes;
  for (const auto& s : kept) boxes.push_back(box_of(s.filter.x));
  for (int j = 0; j < D; ++j) {
    if (matched[static_cast<std::size_t>(j)]) continue;
    const TargetDetection& d = detections[static_cast<std::size_t>(j)];
    const Eigen::Vector3d& size = sizes_[static_cast<std::size_t>(d.colour)];
    std::size_t over = kept.size();
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (kept[k].colour == d.colour && boxes_overlap(boxes[k], d.T_world_brick, size)) {
        over = k;
        break;
      }
    }
    if (over < kept.size()) {
      // one brick seen twice: no birth. But a born track that sees nothing of its own while
      // this detection persists over it, reinit_after frames in a row, is where the brick was:
      // it restarts from the detection (a pushed brick keeps its id)
      State& s = kept[over];
      if (s.id >= 0 && s.detection_index < 0) {
        s.displaced += 1;
        if (s.displaced >= cfg_.reinit_after) {
          s.filter = start(measured[static_cast<std::size_t>(j)]);
          boxes[over] = box_of(s.filter.x);
          s.detection_index = j;
          s.detection = d;
          s.fused = true;
          s.last_seen = stamp;
          s.displaced = 0;
          // trusted again only from a whole brick in view: a part cut by the border or hidden
          // by a neighbour is too easily tiled wrongly to vouch for a track by itself
          s.constrained_seen = whole(d);
          s.needs_whole = !s.constrained_seen;
        }
      }
      continue;
    }
    State st;
    st.colour = d.colour;
    st.filter = start(measured[static_cast<std::size_t>(j)]);
    st.last_seen = stamp;
    st.detection_index = j;
    st.detection = d;
    st.fused = true;
    st.constrained_seen = d.constrained;
    st.rotation_var = {d.covariance(3, 3), d.covariance(4, 4)};
    boxes.push_back(box_of(st.filter.x));
    kept.push_back(std::move(st));
  }
  states_ = one_track_per_brick(std::move(kept));
}

// Two tracks of one colour whose boxes overlap by more than half a footprint are one brick
// seen twice (tilings turned differently far away, a track restarted beside another): a born
// one before a tentative one, then one trusted before (identities a user follows are kept),
// then the one seen this frame, then the one seen more often.
std::vector<MultiTargetTracker::State> MultiTargetTracker::one_track_per_brick(std::vector<State> states) const {
  std::vector<std::size_t> order(states.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t k) {
    const State& s = states[k];
    return std::make_tuple(s.id < 0, !s.constrained_seen, s.detection_index < 0, -s.hits);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<State> kept;
  std::vector<Eigen::Isometry3d> boxes;
  for (const std::size_t k : order) {
    const Eigen::Isometry3d T = box_of(states[k].filter.x);
    bool twice = false;
    for (std::size_t q = 0; q < kept.size() && !twice; ++q) {
      twice = kept[q].colour == states[k].colour &&
              boxes_overlap(boxes[q], T, sizes_[static_cast<std::size_t>(states[k].colour)], 0.5);
    }
    if (twice) continue;
    kept.push_back(std::move(states[k]));
    boxes.push_back(T);
  }
  return kept;
}

std::vector<TargetTrack> MultiTargetTracker::report(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  std::vector<TargetTrack> out;
  for (auto& s : states_) {
    bool born_now = false;
    if (s.id < 0) {
      if (s.hits < cfg_.birth_frames) continue;
      s.id = next_id_++;
      born_now = true;
    }
    s.age += 1;
    TargetTrack t;
    t.id = s.id;
    t.colour = s.colour;
    t.T_world_brick = box_of(s.filter.x);
    const Eigen::Matrix3d R_wb = t.T_world_brick.linear();
    t.covariance.topLeftCorner<3, 3>() = R_wb.transpose() * s.filter.P.topLeftCorner<3, 3>() * R_wb;
    t.covariance(3, 3) = s.rotation_var[0];
    t.covariance(4, 4) = s.rotation_var[1];
    t.covariance(5, 5) = s.filter.P(3, 3);
    const Eigen::Matrix<double, 6, 1> sig = t.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    const bool sure = sig.allFinite() && sig.head<3>().maxCoeff() <= cfg_.max_position_sigma && sig[5] <= cfg_.max_yaw_sigma;
    const bool seen = s.detection_index >= 0;
    const TargetDetection& d = s.detection;
    if (!seen) {
      t.status = TargetStatus::kCoasting;
    } else if (born_now) {
      t.status = TargetStatus::kNew;
    } else if (d.in_image_fraction < kWhole) {
      t.status = TargetStatus::kTruncated;
    } else if (d.visible_fraction < cfg_.occluded_below || !d.constrained) {
      t.status = TargetStatus::kOccluded;
    } else {
      t.status = TargetStatus::kTracked;
    }
    // trusted: seen and fused this frame, every direction sure, and once fixed by a detection
    // that fixed every direction itself (not by ambiguous parts alone)
    t.valid = seen && s.fused && s.constrained_seen && sure;
    t.T_camera_brick = T_camera_world * t.T_world_brick;
    t.visible_fraction = seen ? d.visible_fraction : 0.0;
    t.age = s.age;
    t.detection = s.detection_index;
    out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [](const TargetTrack& a, const TargetTrack& b) { return a.id < b.id; });
  return out;
}

}  // namespace brickfit
