#include "brickfit/colour_labeller.hpp"
#include "brickfit/union_find.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace brickfit {

ColourLabeller::ColourLabeller(const std::vector<HsvRange>& windows) {
  if (windows.empty() || windows.size() > static_cast<std::size_t>(kMaxColours)) {
    throw std::invalid_argument("windows: expected 1 to " + std::to_string(kMaxColours) +
                                " HSV windows, got " + std::to_string(windows.size()));
  }
  for (const auto& w : windows) {
    tables_.push_back(ColourTable::of(w));
    views_.push_back(tables_.back()->view());
  }
  // A block is one colour's (or none's) when every window answers for the whole block and the
  // first window that takes it takes all of it; else its colours are looked up one by one.
  blocks_.assign(1u << 15, 0);
  for (std::uint32_t k = 0; k < (1u << 15); ++k) {
    std::uint8_t code = 0;
    for (std::size_t c = 0; c < views_.size(); ++c) {
      const std::uint32_t b = views_[c].block_code(k);
      if (b == ColourTable::kAllOut) continue;
      code = b == ColourTable::kAllIn ? static_cast<std::uint8_t>(c + 1) : kMixed;
      break;
    }
    blocks_[k] = code;
  }
}

int ColourLabeller::classify(std::uint8_t r, std::uint8_t g, std::uint8_t b) const {
  const std::uint8_t code = blocks_[ColourTable::block_of(r, g, b)];
  if (code != kMixed) return code;
  for (std::size_t c = 0; c < views_.size(); ++c) {
    if (views_[c].contains(r, g, b)) return static_cast<int>(c + 1);
  }
  return 0;
}

int ColourLabeller::label(const cv::Mat& rgb, int step, int min_samples) {
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    throw std::invalid_argument("rgb: expected a non-empty CV_8UC3 (H, W, 3) uint8 image");
  }
  if (step < 1 || step > 64) throw std::invalid_argument("step: expected a grid pitch in [1, 64] pixels, got " + std::to_string(step));
  if (min_samples < 1) throw std::invalid_argument("min_samples: expected >= 1, got " + std::to_string(min_samples));
  step_ = step;
  image_size_ = rgb.size();
  const int off = step / 2;
  const int gw = (rgb.cols - off + step - 1) / step, gh = (rgb.rows - off + step - 1) / step;
  if (gw <= 0 || gh <= 0) {  // an image smaller than half a step: no sample at all
    codes_.create(std::max(gh, 0), std::max(gw, 0), CV_8UC1);
    runs_.clear(), runs_sorted_.clear(), components_.clear();
    component_of_.create(std::max(gh, 0), std::max(gw, 0), CV_32SC1);
    return 0;
  }
  codes_.create(gh, gw, CV_8UC1);
  const std::uint8_t* blocks = blocks_.data();
  // Classification: one table read per sample (a second only in a mixed block).
  for (int j = 0; j < gh; ++j) {
    const auto* row = rgb.ptr<cv::Vec3b>(off + j * step) + off;
    std::uint8_t* out = codes_.ptr<std::uint8_t>(j);
    for (int i = 0; i < gw; ++i, row += step) {
      const std::uint8_t r = (*row)[0], g = (*row)[1], b = (*row)[2];
      const std::uint8_t code = blocks[ColourTable::block_of(r, g, b)];
      out[i] = code != kMixed ? code : static_cast<std::uint8_t>(classify(r, g, b));
    }
  }
  // Runs of one colour per row, joined to the previous row's runs of that colour that touch
  // them (8-connectivity); the root of a set is its first run in raster order.
  runs_.clear();
  parent_.clear();
  std::vector<std::uint8_t>& run_code = run_code_;
  run_code.clear();
  int prev_begin = 0, prev_end = 0;
  for (int j = 0; j < gh; ++j) {
    const std::uint8_t* row = codes_.ptr<std::uint8_t>(j);
    const int row_begin = static_cast<int>(runs_.size());
    int p = prev_begin;
    for (int i = 0; i < gw;) {
      const std::uint8_t code = row[i];
      if (!code) {
        ++i;
        continue;
      }
      int e = i + 1;
      while (e < gw && row[e] == code) ++e;
      const int id = static_cast<int>(runs_.size());
      runs_.push_back({j, i, e});
      run_code.push_back(code);
      parent_.push_back(id);
      while (p < prev_end && runs_[p].x_end < i) ++p;  // previous runs wholly to the left
      for (int q = p; q < prev_end && runs_[q].x_begin <= e; ++q) {
        if (run_code[q] != code) continue;
        join(parent_, q, id);
      }
      i = e;
    }
    prev_begin = row_begin;
    prev_end = static_cast<int>(runs_.size());
  }
  // Components: samples and box per root, the small ones dropped, largest first.
  const int n = static_cast<int>(runs_.size());
  std::vector<int>& root_component = root_component_;
  root_component.assign(n, -1);
  components_.clear();
  std::vector<int>& minx = box_[0], &miny = box_[1], &maxx = box_[2], &maxy = box_[3];
  minx.clear(), miny.clear(), maxx.clear(), maxy.clear();
  run_component_.assign(n, -1);
  for (int r = 0; r < n; ++r) {
    const int root = root_of(parent_, r);
    int& c = root_component[root];
    if (c < 0) {
      c = static_cast<int>(components_.size());
      ColourComponent comp;
      comp.colour = run_code[r] - 1;
      components_.push_back(comp);
      minx.push_back(runs_[r].x_begin), maxx.push_back(runs_[r].x_end - 1);
      miny.push_back(runs_[r].y), maxy.push_back(runs_[r].y);
    }
    run_component_[r] = c;
    components_[c].samples += runs_[r].x_end - runs_[r].x_begin;
    components_[c].run_count += 1;
    minx[c] = std::min(minx[c], runs_[r].x_begin), maxx[c] = std::max(maxx[c], runs_[r].x_end - 1);
    maxy[c] = std::max(maxy[c], runs_[r].y);
  }
  std::vector<int>& order = order_;
  order.resize(components_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return components_[a].samples > components_[b].samples; });
  std::vector<int>& new_index = new_index_;
  new_index.assign(components_.size(), -1);
  std::vector<ColourComponent>& kept = kept_;
  kept.clear();
  for (int c : order) {
    if (components_[c].samples < min_samples) continue;
    new_index[c] = static_cast<int>(kept.size());
    ColourComponent comp = components_[c];
    const int x0 = minx[c] * step, y0 = miny[c] * step;  // sample (x, y) stands for its step x step cell
    const int x1 = std::min(rgb.cols, maxx[c] * step + step), y1 = std::min(rgb.rows, maxy[c] * step + step);
    comp.bbox = cv::Rect(x0, y0, x1 - x0, y1 - y0);
    comp.run_count = 0;
    kept.push_back(comp);
  }
  components_.swap(kept);
  // The runs grouped by component (raster order within each), and the grid of component indices.
  component_of_.create(gh, gw, CV_32SC1);
  component_of_.setTo(-1);
  std::vector<int>& first = first_;
  first.assign(components_.size() + 1, 0);
  for (int r = 0; r < n; ++r) {
    const int c = new_index[run_component_[r]];
    run_component_[r] = c;
    if (c >= 0) ++first[c + 1];
  }
  for (std::size_t c = 0; c < components_.size(); ++c) {
    components_[c].first_run = first[c];
    components_[c].run_count = first[c + 1];
    first[c + 1] += first[c];
  }
  runs_sorted_.resize(first.back());
  for (int r = 0; r < n; ++r) {
    const int c = run_component_[r];
    if (c < 0) continue;
    runs_sorted_[first[c]++] = runs_[r];
    int* cells = component_of_.ptr<int>(runs_[r].y);
    std::fill(cells + runs_[r].x_begin, cells + runs_[r].x_end, c);
  }
  return static_cast<int>(components_.size());
}

int ColourLabeller::points(int i, const cv::Mat& depth, const CameraIntrinsics& camera, float min_depth,
                           float max_depth, float depth_jump, float depth_jump_per_m2, std::vector<float>& xyz,
                           std::vector<std::uint8_t>& interior, std::vector<std::int32_t>& pixels,
                           std::vector<float>& normals) const {
  if (i < 0 || i >= static_cast<int>(components_.size())) {
    throw std::invalid_argument("component: expected an index in [0, " + std::to_string(components_.size()) +
                                "), got " + std::to_string(i));
  }
  if (depth.type() != CV_32FC1 || depth.size() != image_size_) {
    throw std::invalid_argument("depth: expected CV_32FC1 (H, W) float32 metres of the labelled image's size");
  }
  xyz.clear(), interior.clear(), pixels.clear(), normals.clear();
  const int off = step_ / 2, gh = codes_.rows;
  const ColourComponent& comp = components_[i];
  auto depth_at = [&](int x, int y) { return depth.ptr<float>(off + y * step_)[off + x * step_]; };
  auto valid = [&](float z) { return std::isfinite(z) && z >= min_depth && z <= max_depth; };
  for (int r = comp.first_run; r < comp.first_run + comp.run_count; ++r) {
    const ColourRun& run = runs_sorted_[r];
    const int y = run.y, v = off + y * step_;
    const int* up = y > 0 ? component_of_.ptr<int>(y - 1) : nullptr;
    const int* down = y + 1 < gh ? component_of_.ptr<int>(y + 1) : nullptr;
    for (int x = run.x_begin; x < run.x_end; ++x) {
      const float z = depth_at(x, y);
      if (!valid(z)) continue;
      const float jump_here = depth_jump + depth_jump_per_m2 * z * z;
      bool inner = x > run.x_begin && x + 1 < run.x_end && up && down && up[x] == i && down[x] == i;
      if (inner) {
        // a surface, however slanted, has (nearly) no second difference of depth; an edge has
        const float zl = depth_at(x - 1, y), zr = depth_at(x + 1, y), zu = depth_at(x, y - 1), zd = depth_at(x, y + 1);
        inner = valid(zl) && valid(zr) && valid(zu) && valid(zd) && std::abs(zl + zr - 2.0f * z) <= jump_here &&
                std::abs(zu + zd - 2.0f * z) <= jump_here;
      }
      const int u = off + x * step_;
      const float fu = static_cast<float>(u), fv = static_cast<float>(v), s = static_cast<float>(step_);
      const Eigen::Vector3f p = camera.back_project(fu, fv, z);
      xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      // the normal over a baseline of kNormalReach samples each way (depth noise over one
      // sample's baseline would swamp it), where those samples are the component's
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      const int r = kNormalReach;
      if (inner && x - r >= 0 && x + r < codes_.cols && y - r >= 0 && y + r < gh &&
          component_of_.ptr<int>(y)[x - r] == i && component_of_.ptr<int>(y)[x + r] == i &&
          component_of_.ptr<int>(y - r)[x] == i && component_of_.ptr<int>(y + r)[x] == i) {
        const float zl = depth_at(x - r, y), zr = depth_at(x + r, y), zu = depth_at(x, y - r), zd = depth_at(x, y + r);
        const float jump = jump_here * static_cast<float>(r);
        if (valid(zl) && valid(zr) && valid(zu) && valid(zd) && std::abs(zl + zr - 2.0f * z) <= jump &&
            std::abs(zu + zd - 2.0f * z) <= jump) {
          const float d = s * static_cast<float>(r);
          const Eigen::Vector3f dx = camera.back_project(fu + d, fv, zr) - camera.back_project(fu - d, fv, zl);
          const Eigen::Vector3f dy = camera.back_project(fu, fv + d, zd) - camera.back_project(fu, fv - d, zu);
          n = dx.cross(dy);
          const float len = n.norm();
          n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
          if (n.dot(p) > 0.0f) n = -n;  // towards the camera
        }
      }
      normals.insert(normals.end(), {n.x(), n.y(), n.z()});
      interior.push_back(inner ? 1 : 0);
      pixels.push_back(v * depth.cols + u);
    }
  }
  return static_cast<int>(interior.size());
}

}  // namespace brickfit
