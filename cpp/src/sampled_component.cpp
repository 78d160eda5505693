#include "brickfit/sampled_component.hpp"
#include "brickfit/union_find.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace brickfit {

double SampledComponent::step_for(long long area, int budget) {
  if (budget <= 0 || area <= budget) return 1.0;
  // The smallest step of whole eighths whose grid over the area stays within the budget.
  return std::ceil(8.0 * std::sqrt(static_cast<double>(area) / budget)) / 8.0;
}

bool SampledComponent::find(const cv::Mat& rgb, const ColourTable& table, cv::Rect roi, double step) {
  eighths_ = std::max(8, static_cast<int>(std::lround(8.0 * step)));
  region_ = roi & cv::Rect(0, 0, rgb.cols, rgb.rows);
  cells_ = 0;
  classified_ = 0;
  area_ = 0.0;
  bbox_ = cv::Rect();
  row_runs_.clear();
  column_runs_.clear();
  us_.clear();
  vs_.clear();
  cols_ = rows_ = 0;
  if (region_.empty()) return false;
  // The image's grid lines inside the region (keep their capacity: no allocation once grown).
  i0_ = first_line_from(region_.x, eighths_);
  j0_ = first_line_from(region_.y, eighths_);
  for (long long k = i0_; line_of(k, eighths_) < region_.br().x; ++k) us_.push_back(line_of(k, eighths_));
  for (long long k = j0_; line_of(k, eighths_) < region_.br().y; ++k) vs_.push_back(line_of(k, eighths_));
  cols_ = static_cast<int>(us_.size());
  rows_ = static_cast<int>(vs_.size());
  if (cols_ == 0 || rows_ == 0) return false;
  classified_ = static_cast<long long>(cols_) * rows_;
  const size_t n = static_cast<size_t>(cols_) * rows_;
  cell_.resize(n);  // keeps its capacity: nothing allocated once the grids stop growing
  row_run_of_.resize(n);
  column_run_of_.resize(n);
  // A frame fresh from the camera is out of the cache and each sampled row is a stream of its
  // own: all the rows' lines are asked for first, and arrive while the first rows are classified.
  const int row_bytes = 3 * (us_.back() - us_.front() + 1);
  for (int j = 0; j < rows_; ++j) {
    const char* p = reinterpret_cast<const char*>(rgb.ptr<uchar>(v(j)) + 3 * us_.front());
    for (int b = 0; b < row_bytes; b += 64) __builtin_prefetch(p + b);
    __builtin_prefetch(p + row_bytes - 1);
  }
  const ColourTable::View t = table.view();
  const int cols = cols_;
  const int* const us = us_.data();
  std::uint8_t* c = cell_.data();
  for (int j = 0; j < rows_; ++j, c += cols) {
    const uchar* row = rgb.ptr<uchar>(v(j));
    for (int i = 0; i < cols; ++i) {
      const uchar* p = row + 3 * us[i];
      c[i] = t.contains(p[0], p[1], p[2]) ? 1 : 0;
    }
  }
  if (!keep_largest()) return false;
  fill_holes();
  find_runs(rgb, table);
  return cells_ > 0;
}

void SampledComponent::collect_runs(std::uint8_t value) {
  // The runs of samples equal to `value` along each grid row; row_begin_[j] is row j's first.
  runs_.clear();
  row_begin_.resize(static_cast<size_t>(rows_) + 1);
  for (int j = 0; j < rows_; ++j) {
    row_begin_[j] = static_cast<int>(runs_.size());
    const std::uint8_t* c = &cell_[static_cast<size_t>(j) * cols_];
    for (int i = 0; i < cols_; ++i) {
      if (c[i] != value) continue;
      const int a = i;
      while (i + 1 < cols_ && c[i + 1] == value) ++i;
      runs_.push_back({j, a, i});
    }
  }
  row_begin_[rows_] = static_cast<int>(runs_.size());
  parent_.resize(runs_.size());
  for (size_t k = 0; k < runs_.size(); ++k) parent_[k] = static_cast<std::int32_t>(k);
}

void SampledComponent::join_rows(int reach) {
  // Joins the runs of consecutive rows that overlap, or come within `reach` samples of it
  // (1: 8-connected, diagonal neighbours included; 0: 4-connected).
  for (int j = 1; j < rows_; ++j) {
    int p = row_begin_[j - 1];
    for (int r = row_begin_[j]; r < row_begin_[j + 1]; ++r) {
      while (p < row_begin_[j] && runs_[p].b + reach < runs_[r].a) ++p;
      for (int q = p; q < row_begin_[j] && runs_[q].a - reach <= runs_[r].b; ++q) join(parent_, r, q);
    }
  }
}

bool SampledComponent::keep_largest() {
  // 8-connected components of the samples of the colour (as the thesis's segmentation, with
  // OpenCV's connectedComponents at connectivity 8), labelled over runs; the largest is kept
  // (on a tie, the one met first in raster order, as OpenCV's lowest label).
  collect_runs(1);
  if (runs_.empty()) return false;
  join_rows(1);
  size_.assign(runs_.size(), 0);
  for (size_t k = 0; k < runs_.size(); ++k) size_[root_of(parent_, static_cast<int>(k))] += runs_[k].b - runs_[k].a + 1;
  int best = -1;
  for (size_t k = 0; k < runs_.size(); ++k) {
    const int root = root_of(parent_, static_cast<int>(k));
    if (best < 0 || size_[root] > size_[best]) best = root;
  }
  for (size_t k = 0; k < runs_.size(); ++k) {
    if (root_of(parent_, static_cast<int>(k)) == best) continue;
    std::uint8_t* c = &cell_[static_cast<size_t>(runs_[k].j) * cols_];
    std::fill(c + runs_[k].a, c + runs_[k].b + 1, std::uint8_t{0});
  }
  return true;
}

void SampledComponent::fill_holes() {
  // Runs of background that no 4-connected path of background joins to the grid's border are
  // holes (the plate on the brick's top, a highlight) and join the component.
  collect_runs(0);
  join_rows(0);
  size_.assign(runs_.size(), 0);  // here: 1 when the root's set reaches the border
  for (size_t k = 0; k < runs_.size(); ++k) {
    const CellRun& r = runs_[k];
    if (r.j == 0 || r.j == rows_ - 1 || r.a == 0 || r.b == cols_ - 1) size_[root_of(parent_, static_cast<int>(k))] = 1;
  }
  for (size_t k = 0; k < runs_.size(); ++k) {
    if (size_[root_of(parent_, static_cast<int>(k))]) continue;
    std::uint8_t* c = &cell_[static_cast<size_t>(runs_[k].j) * cols_];
    std::fill(c + runs_[k].a, c + runs_[k].b + 1, std::uint8_t{1});
  }
  cells_ = 0;
  for (const std::uint8_t c : cell_) cells_ += c;
}

void SampledComponent::find_runs(const cv::Mat& rgb, const ColourTable& table) {
  const ColourTable::View t = table.view();
  const uchar* const pixels = rgb.data;
  const size_t stride = rgb.step[0];
  long long walked = 0;
  auto colour = [=, &walked](int u, int v) {
    ++walked;
    const uchar* p = pixels + static_cast<size_t>(v) * stride + 3 * static_cast<size_t>(u);
    return t.contains(p[0], p[1], p[2]);
  };
  const std::uint8_t* const cell = cell_.data();
  const int cols = cols_, rows = rows_;
  // Along each sampled row (axis 0: ends along x) and column (axis 1: ends along y), each run
  // of samples in the component; its ends walk outwards pixel by pixel while the colour
  // holds, up to the next sample or the region's border. (The samples at a run's ends are of
  // the colour: a filled hole never touches the outside.)
  long long run_pixels[2] = {0, 0};
  int lo[2] = {region_.br().x, region_.br().y}, hi[2] = {region_.x - 1, region_.y - 1};  // bbox: x, y
  for (int axis = 0; axis < 2; ++axis) {
    const int lines = axis == 0 ? rows : cols, positions = axis == 0 ? cols : rows;
    const int first_px = axis == 0 ? region_.x : region_.y;
    const int last_px = (axis == 0 ? region_.br().x : region_.br().y) - 1;
    auto cell_at = [&](int line, int pos) {
      return axis == 0 ? static_cast<size_t>(line) * cols + pos : static_cast<size_t>(pos) * cols + line;
    };
    auto px = [&](int pos) { return axis == 0 ? u(pos) : v(pos); };  // a position's pixel coordinate
    auto of_colour = [&](int line_px, int at) { return axis == 0 ? colour(at, line_px) : colour(line_px, at); };
    std::vector<PixelRun>& runs = axis == 0 ? row_runs_ : column_runs_;
    std::vector<std::int32_t>& run_of = axis == 0 ? row_run_of_ : column_run_of_;
    for (int line = 0; line < lines; ++line) {
      const int line_px = axis == 0 ? v(line) : u(line);
      for (int pos = 0; pos < positions; ++pos) {
        if (!cell[cell_at(line, pos)]) continue;
        const int start = pos;
        while (pos + 1 < positions && cell[cell_at(line, pos + 1)]) ++pos;
        PixelRun r{line_px, px(start), px(pos)};
        const int before = start == 0 ? first_px : px(start - 1) + 1;
        while (r.first - 1 >= before && of_colour(line_px, r.first - 1)) --r.first;
        const int after = pos + 1 == positions ? last_px : px(pos + 1) - 1;
        while (r.last + 1 <= after && of_colour(line_px, r.last + 1)) ++r.last;
        for (int k = start; k <= pos; ++k) run_of[cell_at(line, k)] = static_cast<int>(runs.size());
        runs.push_back(r);
        run_pixels[axis] += r.length();
        lo[axis] = std::min(lo[axis], r.first);
        hi[axis] = std::max(hi[axis], r.last);
        lo[1 - axis] = std::min(lo[1 - axis], line_px);
        hi[1 - axis] = std::max(hi[1 - axis], line_px);
      }
    }
  }
  classified_ += walked;
  // Each sampled line stands for a step's width of the image (on average: the lines' spacing
  // is the step's floor or ceiling).
  area_ = 0.5 * step() * static_cast<double>(run_pixels[0] + run_pixels[1]);
  if (hi[0] >= lo[0] && hi[1] >= lo[1]) bbox_ = cv::Rect(lo[0], lo[1], hi[0] - lo[0] + 1, hi[1] - lo[1] + 1);
}

bool SampledComponent::inside(int i, int j, int margin) const {
  const size_t k = static_cast<size_t>(j) * cols_ + i;
  if (!cell_[k]) return false;
  const PixelRun& r = row_runs_[row_run_of_[k]];
  const PixelRun& c = column_runs_[column_run_of_[k]];
  const int ui = u(i), vj = v(j);
  // dx, dy: the distances to the edge (half a pixel beyond the run's last pixel) along the row
  // and the column. Where the edge is straight, the distance to it in the maximum norm (the
  // square kernel's) is dx dy / (dx + dy): kept when that exceeds the margin, as a square
  // erosion keeps (stricter near a corner, where dx and dy meet different edges).
  const double dx = std::min(ui - r.first, r.last - ui) + 0.5, dy = std::min(vj - c.first, c.last - vj) + 0.5;
  return dx * dy > margin * (dx + dy);
}

namespace {
// The pixels [lo, hi] (inclusive; lo > hi: none) of a convex polygon on the line where the
// coordinate `axis` (0: y, a row; 1: x, a column) equals `at`.
void polygon_span(const std::vector<cv::Point>& polygon, int axis, int at, int& lo, int& hi) {
  double a = 1e300, b = -1e300;
  const size_t n = polygon.size();
  for (size_t k = 0; k < n; ++k) {
    const cv::Point& p = polygon[k];
    const cv::Point& q = polygon[(k + 1) % n];
    const double pa = axis == 0 ? p.y : p.x, qa = axis == 0 ? q.y : q.x;  // along the line's normal
    const double pb = axis == 0 ? p.x : p.y, qb = axis == 0 ? q.x : q.y;  // along the line
    if (at < std::min(pa, qa) || at > std::max(pa, qa)) continue;
    if (pa == qa) {
      a = std::min({a, pb, qb});
      b = std::max({b, pb, qb});
    } else {
      const double x = pb + (at - pa) * (qb - pb) / (qa - pa);
      a = std::min(a, x);
      b = std::max(b, x);
    }
  }
  if (!(a <= b)) {  // the line misses the polygon
    lo = 0;
    hi = -1;
    return;
  }
  // The pixels whose centres lie within half a pixel of the span: as a rasteriser fills a
  // polygon (OpenCV's fillConvexPoly, which the dense overlap uses).
  lo = static_cast<int>(std::ceil(a - 0.5));
  hi = static_cast<int>(std::floor(b + 0.5));
}
}  // namespace

double SampledComponent::iou(const std::vector<cv::Point>& polygon, cv::Size image_size) const {
  if (cells_ == 0 || polygon.size() < 3) return 0.0;
  const cv::Rect area = (bbox_ | cv::boundingRect(polygon)) & cv::Rect(cv::Point(0, 0), image_size);
  if (area.empty()) return 0.0;
  double inter = 0.0, uni = 0.0;
  // Rows (axis 0) then columns (axis 1), on the grid's lines through the union of the boxes.
  for (int axis = 0; axis < 2; ++axis) {
    const long long first = axis == 0 ? j0_ : i0_;
    const int count = axis == 0 ? rows_ : cols_;
    const int from = axis == 0 ? area.y : area.x;
    const int to = axis == 0 ? area.br().y : area.br().x;
    const std::vector<PixelRun>& runs = axis == 0 ? row_runs_ : column_runs_;
    // The image's grid lines through the union of the boxes (beyond the region too: the
    // polygon's part there counts).
    auto run = runs.begin();
    for (long long k = first_line_from(from, eighths_); line_of(k, eighths_) < to; ++k) {
      const int line = line_of(k, eighths_);
      int lo = 0, hi = -1;
      polygon_span(polygon, axis, line, lo, hi);
      const double poly = std::max(0, hi - lo + 1);
      double comp = 0.0, both = 0.0;
      if (k >= first && k - first < count) {
        while (run != runs.end() && run->line < line) ++run;
        for (auto r = run; r != runs.end() && r->line == line; ++r) {
          comp += r->length();
          both += std::max(0, std::min(hi, r->last) - std::max(lo, r->first) + 1);
        }
      }
      inter += both;
      uni += comp + poly - both;
    }
  }
  return uni > 0.0 ? inter / uni : 0.0;
}

void SampledComponent::paint(cv::Mat& out) const {
  out.setTo(0);
  if (cells_ == 0) return;
  // Whether pixel `at` along a line lies in one of that line's runs.
  auto holds = [](const std::vector<PixelRun>& runs, int line, int at) {
    for (const PixelRun& r : runs) {
      if (r.line == line && at >= r.first && at <= r.last) return true;
    }
    return false;
  };
  // Runs by line, so that each pixel looks at its neighbouring lines' runs only.
  std::vector<std::vector<PixelRun>> by_row(rows_), by_column(cols_);
  for (const PixelRun& r : row_runs_) by_row[first_line_from(r.line, eighths_) - j0_].push_back(r);
  for (const PixelRun& r : column_runs_) by_column[first_line_from(r.line, eighths_) - i0_].push_back(r);
  auto bracket = [this](int at, long long first, int count, int& lo, int& hi, int& nearest) {
    // The last grid line at or before `at`: the largest k with floor(k * step) <= at.
    const long long k = at < 0 ? -1 : (8LL * (at + 1) - 1) / eighths_;
    lo = static_cast<int>(std::clamp<long long>(k - first, 0, count - 1));
    hi = std::min(lo + 1, count - 1);
    const int line_lo = line_of(first + lo, eighths_), line_hi = line_of(first + hi, eighths_);
    nearest = at - line_lo <= line_hi - at ? lo : hi;
    if (k < first) nearest = hi = lo = 0;
  };
  for (int y = 0; y < out.rows; ++y) {
    const int vy = bbox_.y + y;
    int j_lo, j_hi, j_near;
    bracket(vy, j0_, rows_, j_lo, j_hi, j_near);
    uchar* row = out.ptr<uchar>(y);
    for (int x = 0; x < out.cols; ++x) {
      const int ux = bbox_.x + x;
      int i_lo, i_hi, i_near;
      bracket(ux, i0_, cols_, i_lo, i_hi, i_near);
      const bool in_row = holds(by_row[j_near], v(j_near), ux);
      const bool in_column = holds(by_column[i_near], u(i_near), vy);
      const bool near_row = holds(by_row[j_lo], v(j_lo), ux) || holds(by_row[j_hi], v(j_hi), ux);
      const bool near_column = holds(by_column[i_lo], u(i_lo), vy) || holds(by_column[i_hi], u(i_hi), vy);
      row[x] = ((in_row && near_column) || (in_column && near_row)) ? 255 : 0;
    }
  }
}

}  // namespace brickfit
