// Brick detection (thesis sec. 3.1, Fig. 2): HSV thresholding, connected components, the
// largest component is the brick; its pixels' 3D points come from the aligned depth image.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/cloud.hpp"
#include "brickfit/colour_table.hpp"
#include "brickfit/sampled_component.hpp"

namespace brickfit {

// The most pixels the erosion may take off a component's border (its kernel grows with it).
constexpr int kMaxErosion = 100;

struct SegmentationResult {
  bool found = false;
  int pixel_count = 0;   // pixels in the largest component, its holes filled
  cv::Rect bbox;         // its bounding box, full-image pixel coordinates
  long long classified = 0;  // pixels whose colour was looked up (the region's, or the samples' and edges')
};

// Holds the working buffers so that segmenting frame after frame allocates nothing once the
// buffers have reached the size of the largest region seen.
class Segmenter {
 public:
  // rgb: CV_8UC3 in RGB order. roi: the region searched, in full-image pixels; an empty
  // rectangle means the whole image; it is clipped to the image. Components smaller than
  // min_pixels do not count as a brick. The component's holes are filled (a plate on the
  // brick, a highlight). erosion: pixels taken off its border before back-projection (their
  // depth often belongs to the ground behind: lateral noise and mixed pixels).
  SegmentationResult segment(const cv::Mat& rgb, const HsvRange& range, cv::Rect roi,
                             int min_pixels, int erosion = 0);

  // The last result's component (holes filled, before erosion) as a full-size CV_8U mask.
  void full_mask(cv::Mat& out, cv::Size image_size) const;

  // Back-projects the last component's pixels (after erosion) with valid depth (finite, within
  // [min_depth, max_depth]) into out (camera frame, metres), on a regular pixel grid whose
  // stride keeps at most about max_points points (all pixels when max_points <= 0). Sampled
  // (set_budget): the component's samples that the erosion would keep, thinned evenly (about one
  // in r of the grid's columns and of its rows) to about max_points; max_points 0: every pixel of the
  // component painted from its runs (SampledComponent::paint), eroded.
  // depth: CV_32FC1 in metres, aligned with the colour image (so of its size; the camera's
  // size too, else std::invalid_argument). Returns the number of points.
  int back_project(const cv::Mat& depth, const CameraIntrinsics& camera, int max_points,
                   float min_depth, float max_depth, Cloud& out) const;

  // Intersection over union of the last component (filled, before erosion) and a polygon in
  // full-image pixels (e.g. the silhouette of a fitted brick); 0 when nothing was found.
  double silhouette_iou(const std::vector<cv::Point>& polygon);

  // The last component's outline (filled, before erosion): the centres of the pixels of its
  // external contour, in order along it, full-image coordinates, written into out (cleared first).
  // Pixels on the image's border or on the searched region's border are left out: the
  // component is cut there, so they are not the brick's edge. Returns their number.
  int outline(std::vector<Eigen::Vector2f>& out) const;

  // True when the last component touches a border of the searched region that is not the
  // image's border: the brick may continue beyond it (a region predicted too small).
  bool clipped_by_region() const;

  const SegmentationResult& last() const { return last_; }

  // Classify colours by the lookup table (default; colour_table.hpp) or by converting the
  // region to HSV and testing the window (the thesis's way): the same pixels either way.
  void set_colour_table(bool use) { use_table_ = use; }

  // Classify on a fixed budget (sampled_component.hpp): at most about `samples` pixels of a
  // searched region, on a grid whose step grows with the region, the edges refined at full
  // resolution along the sampled rows and columns; a component found with fewer than an eighth
  // of them is searched again in its own box grown by a margin, on a finer grid. A search of
  // the whole image (an empty roi) has four times the budget. 0 (the default): every pixel (the thesis's
  // way; exact, and its cost grows with the region). Needs the colour table (with the HSV
  // conversion every pixel is classified).
  void set_budget(int samples);
  int budget() const { return budget_; }
  // The last segmentation was sampled: its component is the SampledComponent below.
  bool sampled() const { return sampled_mode_; }
  const SampledComponent& sampled_component() const { return sampled_[active_]; }

 private:
  // Each working image is a view into a storage that only grows (segmentation.cpp).
  cv::Mat hsv_store_, bin_store_, bin_wrap_store_, labels_store_, core_store_, filled_store_, scratch_store_;
  cv::Mat hsv_, bin_, bin_wrap_, labels_, stats_, centroids_, scratch_;
  cv::Mat filled_;  // the component with its holes filled, inside its bounding box, CV_8U
  cv::Mat core_;    // the same, eroded: the pixels back-projected
  std::vector<std::vector<cv::Point>> contours_;
  cv::Mat poly_store_, comp_store_, poly_, comp_;  // silhouette_iou's buffers
  std::vector<cv::Point> shifted_;
  bool use_table_ = true;
  int budget_ = 0;
  bool sampled_mode_ = false;
  SampledComponent sampled_[2];  // the region's grid, and the finer one around its component
  int active_ = 0;               // which of the two the result is
  int erosion_ = 0;
  mutable std::vector<cv::Point> kept_;  // back_project_sampled's samples, then pixels (keeps its capacity)
  mutable std::vector<std::uint8_t> keep_column_, keep_row_;  // its thinning: the grid lines kept
  SegmentationResult segment_sampled(const cv::Mat& rgb, const ColourTable& table, int min_pixels, bool search_all);
  int back_project_sampled(const cv::Mat& depth, const CameraIntrinsics& camera, int max_points, float min_depth,
                           float max_depth, Cloud& out) const;
  std::shared_ptr<const ColourTable> table_;
  cv::Rect roi_;
  cv::Size image_size_;  // of the last image segmented
  int label_ = -1;
  SegmentationResult last_;
};

}  // namespace brickfit
