#include "brickfit/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "brickfit/checks.hpp"
#include "brickfit/colour_table.hpp"
#include "brickfit/instrument.hpp"

namespace brickfit {

namespace {
// A view of `size` into `storage`, which is reallocated only when a larger size (or another
// type) is asked for than it holds: the tracker's region changes size every frame, and after
// the first frames this allocates nothing.
cv::Mat grown_view(cv::Mat& storage, cv::Size size, int type) {
  if (storage.type() != type || storage.rows < size.height || storage.cols < size.width) {
    storage.create(std::max(storage.rows, size.height), std::max(storage.cols, size.width), type);
  }
  return storage(cv::Rect(cv::Point(0, 0), size));
}
}  // namespace

SegmentationResult Segmenter::segment(const cv::Mat& rgb, const HsvRange& range, cv::Rect roi,
                                      int min_pixels, int erosion) {
  last_ = SegmentationResult{};
  label_ = -1;
  if (erosion < 0 || erosion > kMaxErosion) {
    throw std::invalid_argument("erosion: expected 0 to " + std::to_string(kMaxErosion) + " pixels, got " +
                                std::to_string(erosion));
  }
  if (min_pixels < 1) throw std::invalid_argument("min_pixels: expected >= 1, got " + std::to_string(min_pixels));
  if (rgb.type() != CV_8UC3 || rgb.empty()) {
    throw std::invalid_argument("rgb: expected a non-empty uint8 (H, W, 3) image, got a " + describe_image(rgb));
  }
  image_size_ = rgb.size();
  const cv::Rect image(0, 0, rgb.cols, rgb.rows);
  roi_ = roi.empty() ? image : (roi & image);
  if (roi_.empty()) return last_;

  erosion_ = erosion;
  sampled_mode_ = budget_ > 0 && use_table_;
  if (sampled_mode_) {
    if (!table_ || !same_window(table_->range(), range)) table_ = ColourTable::of(range);
    return segment_sampled(rgb, *table_, min_pixels, roi.empty());
  }

  last_.classified = roi_.area();
  const cv::Mat view = rgb(roi_);
  bin_ = grown_view(bin_store_, roi_.size(), CV_8UC1);
  labels_ = grown_view(labels_store_, roi_.size(), CV_32SC1);
  if (use_table_) {
    // One lookup per pixel (colour_table.hpp): the same classification as the HSV path below.
    if (!table_ || !same_window(table_->range(), range)) table_ = ColourTable::of(range);
    const ColourTable& table = *table_;
    for (int y = 0; y < view.rows; ++y) {
      const uchar* p = view.ptr<uchar>(y);
      uchar* q = bin_.ptr<uchar>(y);
      for (int x = 0; x < view.cols; ++x, p += 3) q[x] = table.contains(p[0], p[1], p[2]) ? 255 : 0;
    }
  } else {
    hsv_ = grown_view(hsv_store_, roi_.size(), CV_8UC3);
    if (range.wraps()) bin_wrap_ = grown_view(bin_wrap_store_, roi_.size(), CV_8UC1);
    const instrument::ThirdParty opencv(instrument::Library::opencv);
    hsv_window_mask(view, range, hsv_, bin_wrap_, bin_);
  }

  int n = 0;
  {
    // Its stats and centroids have a row per component: OpenCV sizes (and so allocates) them.
    const instrument::ThirdParty opencv(instrument::Library::opencv);
    n = cv::connectedComponentsWithStats(bin_, labels_, stats_, centroids_, 8, CV_32S);
  }
  int best = -1;
  int best_area = 0;
  for (int i = 1; i < n; ++i) {  // label 0 is the background
    const int area = stats_.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) {
      best_area = area;
      best = i;
    }
  }
  if (best < 0 || best_area < std::max(1, min_pixels)) return last_;

  label_ = best;
  last_.found = true;
  last_.pixel_count = best_area;
  last_.bbox = cv::Rect(stats_.at<int>(best, cv::CC_STAT_LEFT) + roi_.x,
                        stats_.at<int>(best, cv::CC_STAT_TOP) + roi_.y,
                        stats_.at<int>(best, cv::CC_STAT_WIDTH),
                        stats_.at<int>(best, cv::CC_STAT_HEIGHT));
  const cv::Rect local(last_.bbox.x - roi_.x, last_.bbox.y - roi_.y, last_.bbox.width,
                       last_.bbox.height);
  core_ = grown_view(core_store_, local.size(), CV_8UC1);
  filled_ = grown_view(filled_store_, local.size(), CV_8UC1);
  scratch_ = grown_view(scratch_store_, local.size(), CV_8UC1);
  const instrument::ThirdParty opencv(instrument::Library::opencv);
  cv::compare(labels_(local), best, core_, cv::CMP_EQ);
  // Fill the component's holes: the white plate on a brick's top (or a specular spot) is
  // enclosed by the brick's colour, and its pixels and depth are the brick's too.
  // Every pixel of the external contour (CHAIN_APPROX_NONE): outline() reads them. (OpenCV
  // allocates the contours and its own work buffers inside findContours and drawContours.)
  core_.copyTo(scratch_);  // findContours may modify its input
  cv::findContours(scratch_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(core_, contours_, -1, cv::Scalar(255), cv::FILLED);
  core_.copyTo(filled_);
  last_.pixel_count = cv::countNonZero(filled_);
  if (erosion > 0) {
    // BORDER_ISOLATED: core_ is a view into a larger buffer, whose pixels beyond it are stale.
    cv::erode(core_, core_, cv::Mat(), cv::Point(-1, -1), erosion, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED,
              cv::Scalar(0));
  }
  return last_;
}

void Segmenter::set_budget(int samples) {
  if (samples < 0 || samples > 100000000) {
    throw std::invalid_argument("budget: expected 0 (every pixel) to 100000000 samples, got " + std::to_string(samples));
  }
  budget_ = samples;
}

SegmentationResult Segmenter::segment_sampled(const cv::Mat& rgb, const ColourTable& table, int min_pixels,
                                                bool search_all) {
  const int budget = search_all ? 4 * budget_ : budget_;
  active_ = 0;
  SampledComponent& coarse = sampled_[0];
  const bool found = coarse.find(rgb, table, roi_, SampledComponent::step_for(roi_.area(), budget));
  last_.classified = coarse.classified();
  if (!found) return last_;
  if (coarse.step_eighths() > 8 && coarse.cells() < budget_ / 8) {
    // Few samples on the component: search again around it, on a grid for the budget there.
    const cv::Rect b = coarse.bbox();
    const int margin = static_cast<int>(std::ceil(2 * coarse.step()));
    const int mx = margin + b.width / 4, my = margin + b.height / 4;
    const cv::Rect around = cv::Rect(b.x - mx, b.y - my, b.width + 2 * mx, b.height + 2 * my) & roi_;
    SampledComponent& fine = sampled_[1];
    const bool fine_found = fine.find(rgb, table, around, SampledComponent::step_for(around.area(), budget_));
    last_.classified += fine.classified();
    if (fine_found) {
      // Kept unless the component reaches the margin's border (then it continues beyond it).
      const cv::Rect f = fine.bbox();
      const bool cut = (f.x <= around.x && around.x > roi_.x) || (f.y <= around.y && around.y > roi_.y) ||
                       (f.br().x >= around.br().x && around.br().x < roi_.br().x) ||
                       (f.br().y >= around.br().y && around.br().y < roi_.br().y);
      if (!cut && fine.step_eighths() < coarse.step_eighths()) active_ = 1;
    }
  }
  const SampledComponent& c = sampled_[active_];
  if (c.area() < std::max(1, min_pixels)) return last_;
  label_ = 1;
  last_.found = true;
  last_.pixel_count = static_cast<int>(std::lround(c.area()));
  last_.bbox = c.bbox();
  return last_;
}

double Segmenter::silhouette_iou(const std::vector<cv::Point>& polygon) {
  if (label_ < 0 || polygon.size() < 3) return 0.0;
  if (sampled_mode_) return sampled_[active_].iou(polygon, image_size_);
  // Work inside the searched region, on the union of the component's and polygon's boxes.
  // The fitted polygon may reach beyond the searched region: all of it counts.
  const cv::Rect area = (last_.bbox | cv::boundingRect(polygon)) & cv::Rect(cv::Point(0, 0), image_size_);
  if (area.empty()) return 0.0;
  poly_ = grown_view(poly_store_, area.size(), CV_8UC1);
  poly_.setTo(0);
  shifted_.assign(polygon.begin(), polygon.end());  // keeps its capacity: no allocation after the first
  for (auto& p : shifted_) p -= area.tl();
  {
    const instrument::ThirdParty opencv(instrument::Library::opencv);
    cv::fillConvexPoly(poly_, shifted_, cv::Scalar(255));
  }
  comp_ = grown_view(comp_store_, area.size(), CV_8UC1);
  comp_.setTo(0);
  filled_.copyTo(comp_(last_.bbox - area.tl()));
  const int component = last_.pixel_count;
  const int polygon_area = cv::countNonZero(poly_);
  cv::bitwise_and(poly_, comp_, comp_);
  const int inter = cv::countNonZero(comp_);
  const int uni = component + polygon_area - inter;
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

void Segmenter::full_mask(cv::Mat& out, cv::Size image_size) const {
  if (image_size.width < 1 || image_size.height < 1) {
    throw std::invalid_argument("height, width: expected a positive image size, got " +
                                std::to_string(image_size.height) + "x" + std::to_string(image_size.width));
  }
  out.create(image_size, CV_8UC1);
  out.setTo(0);
  if (label_ < 0) return;
  if (image_size != image_size_) {
    throw std::invalid_argument("image_size (height, width): expected the segmented image's " + std::to_string(image_size_.height) +
                                "x" + std::to_string(image_size_.width) + ", got " +
                                std::to_string(image_size.height) + "x" + std::to_string(image_size.width));
  }
  if (sampled_mode_) {
    cv::Mat box = out(last_.bbox);
    sampled_[active_].paint(box);
    return;
  }
  filled_.copyTo(out(last_.bbox));
}

int Segmenter::back_project(const cv::Mat& depth, const CameraIntrinsics& camera,
                            int max_points, float min_depth, float max_depth, Cloud& out) const {
  out.clear();
  if (!(min_depth >= 0.0f) || !(max_depth > min_depth) || !(max_depth <= kMaxCoordinate)) {
    throw std::invalid_argument("min_depth, max_depth: expected 0 <= min_depth < max_depth <= " +
                                std::to_string(static_cast<int>(kMaxCoordinate)) + " m, got " +
                                std::to_string(min_depth) + ", " + std::to_string(max_depth));
  }
  if (max_points < 0) throw std::invalid_argument("max_points: expected >= 0 (0 = all), got " + std::to_string(max_points));
  if (label_ < 0) return 0;
  // The component's pixels index the depth image: it must be the segmented image's size.
  validate_image(depth, CV_32FC1, image_size_.height, image_size_.width, "depth");
  if (camera.width != depth.cols || camera.height != depth.rows) {
    throw std::invalid_argument("camera: expected intrinsics of the depth image's " + std::to_string(depth.rows) +
                                "x" + std::to_string(depth.cols) + ", got " + std::to_string(camera.height) + "x" +
                                std::to_string(camera.width));
  }
  if (sampled_mode_) return back_project_sampled(depth, camera, max_points, min_depth, max_depth, out);
  int stride = 1;
  if (max_points > 0 && last_.pixel_count > max_points) {
    stride = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(last_.pixel_count) /
                                                  max_points)));
  }
  const cv::Rect& box = last_.bbox;
  // A grid fixed to image coordinates, so the same pixels are sampled from frame to frame.
  const int u0 = ((box.x + stride - 1) / stride) * stride;
  const int v0 = ((box.y + stride - 1) / stride) * stride;
  for (int v = v0; v < box.y + box.height; v += stride) {
    const uchar* core_row = core_.ptr<uchar>(v - box.y);
    const float* depth_row = depth.ptr<float>(v);
    for (int u = u0; u < box.x + box.width; u += stride) {
      if (!core_row[u - box.x]) continue;
      const float z = depth_row[u];
      if (!(z >= min_depth && z <= max_depth)) continue;  // also rejects NaN
      const Eigen::Vector3f p = camera.back_project(static_cast<float>(u), static_cast<float>(v), z);
      out.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    }
  }
  return static_cast<int>(out.size());
}

int Segmenter::back_project_sampled(const cv::Mat& depth, const CameraIntrinsics& camera, int max_points,
                                    float min_depth, float max_depth, Cloud& out) const {
  const SampledComponent& c = sampled_[active_];
  if (max_points == 0) {
    // Every pixel (Tracker::thesis_rms): the component painted at full resolution from its runs,
    // eroded as the dense path erodes. On demand: this allocates.
    cv::Mat painted(last_.bbox.size(), CV_8UC1);
    c.paint(painted);
    if (erosion_ > 0) {
      cv::erode(painted, painted, cv::Mat(), cv::Point(-1, -1), erosion_, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    const cv::Rect& box = last_.bbox;
    for (int y = 0; y < box.height; ++y) {
      const uchar* m = painted.ptr<uchar>(y);
      const float* depth_row = depth.ptr<float>(box.y + y);
      for (int x = 0; x < box.width; ++x) {
        const float z = depth_row[box.x + x];
        if (!m[x] || !(z >= min_depth && z <= max_depth)) continue;
        const Eigen::Vector3f p = camera.back_project(static_cast<float>(box.x + x), static_cast<float>(box.y + y), z);
        out.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      }
    }
    return static_cast<int>(out.size());
  }
  // The component's samples that the erosion keeps (their grid columns and rows), then, where
  // more than max_points, an even share of them: a sample is kept when its grid column and its
  // grid row are, the columns (rows) kept where floor(k / r) steps, r = sqrt(samples /
  // max_points), so about one in r of each; k counts the image's grid lines, so the same
  // pixels are kept from frame to frame while the grid and r hold. The points stay close to
  // max_points at every size (a whole-number thinning jumps by up to (k + 1)^2 / k^2).
  kept_.clear();
  for (int j = 0; j < c.grid_rows(); ++j) {
    for (int i = 0; i < c.grid_cols(); ++i) {
      if (c.inside(i, j, erosion_)) kept_.emplace_back(i, j);
    }
  }
  if (max_points > 0 && static_cast<int>(kept_.size()) > max_points) {
    double r = std::sqrt(static_cast<double>(kept_.size()) / max_points);
    // The share kept is about 1 / r^2, not exactly: r grows by 2 % until max_points hold.
    for (;;) {
      auto flag_lines = [r](std::vector<std::uint8_t>& flags, long long first, int count) {
        flags.resize(static_cast<size_t>(count));
        for (int k = 0; k < count; ++k) flags[k] = std::floor((first + k + 1) / r) > std::floor((first + k) / r);
      };
      flag_lines(keep_column_, c.first_column(), c.grid_cols());
      flag_lines(keep_row_, c.first_row(), c.grid_rows());
      int n = 0;
      for (const cv::Point& g : kept_) n += keep_column_[g.x] & keep_row_[g.y];
      if (n <= max_points) break;
      r *= 1.02;
    }
    kept_.erase(std::remove_if(kept_.begin(), kept_.end(),
                               [&](const cv::Point& g) { return !(keep_column_[g.x] & keep_row_[g.y]); }),
                kept_.end());
  }
  // The depths asked for first (each is a cache line of its own in a frame fresh from the
  // camera), then read.
  for (cv::Point& g : kept_) {
    g = cv::Point(c.u(g.x), c.v(g.y));
    __builtin_prefetch(depth.ptr<float>(g.y) + g.x);
  }
  for (const cv::Point& px : kept_) {
    const float z = depth.ptr<float>(px.y)[px.x];
    if (!(z >= min_depth && z <= max_depth)) continue;  // also rejects NaN
    const Eigen::Vector3f p = camera.back_project(static_cast<float>(px.x), static_cast<float>(px.y), z);
    out.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return static_cast<int>(out.size());
}

bool Segmenter::clipped_by_region() const {
  if (label_ < 0) return false;
  const cv::Rect& b = last_.bbox;
  return (b.x <= roi_.x && roi_.x > 0) || (b.y <= roi_.y && roi_.y > 0) ||
         (b.br().x >= roi_.br().x && roi_.br().x < image_size_.width) ||
         (b.br().y >= roi_.br().y && roi_.br().y < image_size_.height);
}

int Segmenter::outline(std::vector<Eigen::Vector2f>& out) const {
  out.clear();
  if (label_ < 0) return 0;
  // The filled component's external contour, in order along it (found in segment()).
  const cv::Point offset = last_.bbox.tl();
  // Where the component is cut: the searched region's border (the image's at most).
  const int u_min = roi_.x + 1, v_min = roi_.y + 1;
  const int u_max = roi_.br().x - 2, v_max = roi_.br().y - 2;
  if (sampled_mode_) {
    // The runs' ends, in order around the component (clockwise in the image): the columns'
    // tops left to right, the rows' right ends top to bottom, the columns' bottoms right to
    // left, the rows' left ends bottom to top. So an even sub-sampling (the refinement's
    // max_edge_points) takes every side alike.
    auto add = [&](int u, int v) {
      if (u >= u_min && u <= u_max && v >= v_min && v <= v_max) out.emplace_back(static_cast<float>(u), static_cast<float>(v));
    };
    const SampledComponent& c = sampled_[active_];
    const auto& rows = c.row_runs();
    const auto& columns = c.column_runs();
    for (const PixelRun& r : columns) add(r.line, r.first);
    for (const PixelRun& r : rows) add(r.last, r.line);
    for (auto r = columns.rbegin(); r != columns.rend(); ++r) {
      if (r->last != r->first) add(r->line, r->last);
    }
    for (auto r = rows.rbegin(); r != rows.rend(); ++r) {
      if (r->last != r->first) add(r->first, r->line);
    }
    return static_cast<int>(out.size());
  }
  for (const auto& contour : contours_) {
    for (const cv::Point& p : contour) {
      const int u = p.x + offset.x, v = p.y + offset.y;
      if (u < u_min || u > u_max || v < v_min || v > v_max) continue;
      out.emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
  }
  return static_cast<int>(out.size());
}

}  // namespace brickfit
