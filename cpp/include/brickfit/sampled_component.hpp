// Segmentation on a fixed budget (beyond the thesis, whose segmentation classifies every pixel
// of the frame, sec. 3.1): the searched region is classified on a grid of sampled pixels whose
// step grows with the region, so that a brick filling the view costs what a distant one does
// (the step is a multiple of an eighth of a pixel, not a whole number of pixels: the samples
// stay close to the budget at every size instead of jumping by (s + 1)^2 / s^2 with each
// whole step);
// the largest 8-connected component of the samples is the brick, its holes are filled, and its
// edges are found at full resolution along every sampled row and column (a walk of less than
// one step from the last sample inside). What the tracker needs from it: a few hundred points
// on the brick, its outline, its box, its area and its overlap with a fitted silhouette.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "brickfit/colour_table.hpp"

namespace brickfit {

// The component along one sampled row (line = v; first, last = u) or column (line = u;
// first, last = v): its first and last pixel there, full-image coordinates, inclusive.
struct PixelRun {
  int line = 0;
  int first = 0;
  int last = 0;
  int length() const { return last - first + 1; }
};

class SampledComponent {
 public:
  // The grid step (pixels, a multiple of 1/8) that keeps a region of `area` pixels to at most
  // `budget` samples: the smallest such multiple of an eighth, at least 1.
  static double step_for(long long area, int budget);
  // The pixel coordinate of grid line k (k >= 0) at a step of `eighths` / 8 pixels:
  // floor(k * step): lines a step apart on average (whole pixels, the spacing's floor or ceiling).
  static int line_of(long long k, int eighths) { return static_cast<int>(k * eighths / 8); }
  // The first grid line at or after pixel x (x >= 0): the smallest k with line_of(k) >= x.
  static long long first_line_from(int x, int eighths) { return (8LL * x + eighths - 1) / eighths; }

  // Samples `roi` (clipped to the image; rgb: CV_8UC3, RGB) on the pixels whose coordinates
  // are grid lines, floor(k * step) for whole k, in both axes (a grid fixed to the image: the
  // same pixels from frame to frame while the step holds; `step` is rounded to an eighth),
  // keeps the largest 8-connected component of the pixels `table` contains, fills its holes
  // (sampled background that no 4-connected path joins to the grid's border) and finds its
  // edges along the sampled rows and columns. False when no sample is of the colour.
  bool find(const cv::Mat& rgb, const ColourTable& table, cv::Rect roi, double step);

  double step() const { return eighths_ / 8.0; }  // pixels
  int step_eighths() const { return eighths_; }
  const cv::Rect& region() const { return region_; }  // the region sampled (clipped)
  int cells() const { return cells_; }                // samples in the component, holes filled
  // Estimated pixels in the component (holes filled): the runs' lengths times the step, the
  // mean of the rows' and the columns' estimates (exact with step 1).
  double area() const { return area_; }
  const cv::Rect& bbox() const { return bbox_; }      // from the runs' ends and lines
  long long classified() const { return classified_; }  // pixels looked up: samples and the edges' walks
  const std::vector<PixelRun>& row_runs() const { return row_runs_; }
  const std::vector<PixelRun>& column_runs() const { return column_runs_; }

  // The grid: columns i at u = line_of(i0 + i), rows j at v = line_of(j0 + j), where i0 and j0
  // (first_column(), first_row()) are the image's grid lines at the region's top-left corner.
  int grid_cols() const { return cols_; }
  int grid_rows() const { return rows_; }
  int u(int i) const { return us_[static_cast<size_t>(i)]; }
  int v(int j) const { return vs_[static_cast<size_t>(j)]; }
  long long first_column() const { return i0_; }
  long long first_row() const { return j0_; }
  bool in(int i, int j) const { return cell_[static_cast<size_t>(j) * cols_ + i] != 0; }
  // A sample of the component that a `margin`-pixel erosion (a square kernel) would keep,
  // judged from the edges of its row's and its column's runs.
  bool inside(int i, int j, int margin) const;

  // Intersection over union of the component and a convex polygon (full-image pixels), from the
  // sampled rows and columns: each row's runs against the polygon's span on that row.
  double iou(const std::vector<cv::Point>& polygon, cv::Size image_size) const;

  // Paints the component into `out` (CV_8UC1, the bbox's size, written whole): each pixel takes
  // its row's runs at the nearest sampled row and its column's runs at the nearest sampled
  // column (both must hold it), so the edges are exact on the sampled lines and within half
  // a step between them.
  void paint(cv::Mat& out) const;

 private:
  struct CellRun {
    int j, a, b;  // grid row, first and last column
  };
  void collect_runs(std::uint8_t value);
  void join_rows(int reach);
  bool keep_largest();
  void fill_holes();
  void find_runs(const cv::Mat& rgb, const ColourTable& table);

  int eighths_ = 8, cols_ = 0, rows_ = 0, cells_ = 0;
  long long i0_ = 0, j0_ = 0;
  std::vector<int> us_, vs_;          // the grid's columns' and rows' pixel coordinates
  cv::Rect region_, bbox_;
  double area_ = 0.0;
  long long classified_ = 0;
  std::vector<std::uint8_t> cell_;    // per sample: 1 in the component (after labelling and filling)
  std::vector<CellRun> runs_;         // the labelling's runs of samples, row by row
  std::vector<std::int32_t> row_begin_, parent_, size_;
  std::vector<std::int32_t> row_run_of_, column_run_of_;  // per sample in the component: its runs
  std::vector<PixelRun> row_runs_, column_runs_;
};

}  // namespace brickfit
