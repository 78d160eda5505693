// One pass over a frame for every colour (many bricks, docs/multi_tracking.md): each pixel of
// a grid classified once into {none, colour 1..K} by a lookup in a table built from the bricks'
// HSV windows (colour_table.hpp: the same per-pixel test as the thesis's segmentation), then
// the connected components of every colour labelled together over runs (8-connectivity, a
// union-find), with a few statistics each. Nothing is allocated once the buffers have grown
// to the image's grid.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "brickfit/brick.hpp"
#include "brickfit/camera.hpp"
#include "brickfit/colour_table.hpp"

namespace brickfit {

struct ColourComponent {
  int colour = 0;        // index into the labeller's windows (0-based)
  int samples = 0;       // grid samples in the component
  cv::Rect bbox;         // full-image pixels, the samples' box grown by the step
  int first_run = 0;     // its runs: runs()[first_run, first_run + run_count)
  int run_count = 0;
};

// A horizontal run of one colour's samples on the grid (grid coordinates, x_end exclusive).
struct ColourRun {
  int y = 0, x_begin = 0, x_end = 0;
};

class ColourLabeller {
 public:
  static constexpr int kMaxColours = 8;
  static constexpr std::uint8_t kMixed = 0xff;  // a table block that a window's border crosses
  static constexpr int kNormalReach = 3;         // samples each way a normal is taken over

  // windows: one per colour, at most kMaxColours; where windows overlap, the first wins.
  explicit ColourLabeller(const std::vector<HsvRange>& windows);

  // Classifies the pixels at (step * i + step / 2, step * j + step / 2) of rgb (CV_8UC3, RGB),
  // then labels the components; those with fewer than min_samples samples are dropped.
  // Returns their number; components() lists them, largest first.
  int label(const cv::Mat& rgb, int step, int min_samples);

  // The colour code (0 none, c + 1 colour c) of pixel (u, v)'s colour, by the table.
  int classify(std::uint8_t r, std::uint8_t g, std::uint8_t b) const;

  const std::vector<ColourComponent>& components() const { return components_; }
  const std::vector<ColourRun>& runs() const { return runs_sorted_; }
  // The grid of colour codes of the last label() (CV_8UC1, grid size).
  const cv::Mat& codes() const { return codes_; }
  int step() const { return step_; }
  int colours() const { return static_cast<int>(tables_.size()); }

  // The samples of component i, back-projected with the aligned depth (CV_32FC1, metres, the
  // rgb's size): xyz (camera frame) of the samples with a valid depth in [min_depth, max_depth],
  // and for each whether it is interior (its four grid neighbours are of the same component and
  // the depth's second differences across it, horizontal and vertical, within depth_jump: a
  // slanted face passes, an edge does not; border samples are mixed pixels more often),
  // its pixel index (v * width + u) and, for interior samples, the surface normal (camera
  // frame, unit, towards the camera) from the points kNormalReach samples away each way (the
  // cross product of the horizontal and vertical differences; zero where those are not the
  // component's, or lie across an edge in depth).
  // Returns the number of samples written (into the cleared vectors).
  // The edge threshold at depth z is depth_jump + depth_jump_per_m2 z^2 (depth noise grows so).
  int points(int i, const cv::Mat& depth, const CameraIntrinsics& camera, float min_depth, float max_depth,
             float depth_jump, float depth_jump_per_m2, std::vector<float>& xyz, std::vector<std::uint8_t>& interior,
             std::vector<std::int32_t>& pixels, std::vector<float>& normals) const;

 private:
  std::vector<std::shared_ptr<const ColourTable>> tables_;
  std::vector<ColourTable::View> views_;
  std::vector<std::uint8_t> blocks_;  // 2^15 blocks of 8 x 8 x 8 colours: code, or kMixed
  cv::Mat codes_;
  cv::Mat component_of_;  // CV_32S, grid: component index, or -1
  int step_ = 1;
  cv::Size image_size_;
  std::vector<ColourRun> runs_;         // in raster order
  std::vector<std::int32_t> parent_;    // union-find over runs_ (union_find.hpp)
  std::vector<int> run_component_;      // runs_ index -> component, or -1
  std::vector<ColourRun> runs_sorted_;  // grouped by component
  std::vector<ColourComponent> components_;
  // label()'s scratch, kept so that a frame allocates nothing once they have grown
  std::vector<std::uint8_t> run_code_;
  std::vector<int> root_component_, order_, new_index_, first_;
  std::vector<int> box_[4];
  std::vector<ColourComponent> kept_;
};

}  // namespace brickfit
