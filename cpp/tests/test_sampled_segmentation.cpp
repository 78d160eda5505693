// The fixed-budget segmentation (sampled_component.hpp) against the dense one (every pixel),
// on images whose truth is known: a brick-like convex polygon with a plate-like hole.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "brickfit/segmentation.hpp"

using namespace brickfit;

namespace {
const HsvRange kRed = Brick::mbzirc("red").hsv;

// A tilted, brick-like quadrilateral of red on grey, a white plate inside it, and a small red
// speck elsewhere (a second component the largest must win over).
struct Picture {
  cv::Mat rgb;
  std::vector<cv::Point> outline;
};
Picture picture(int width, int height, double scale) {
  Picture p;
  p.rgb = cv::Mat(height, width, CV_8UC3, cv::Scalar(110, 112, 105));
  const cv::Point2d c(0.5 * width, 0.55 * height);
  const double a = 0.35;  // rad
  const double hw = 80 * scale, hh = 45 * scale;
  for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const double x = sx * hw, y = sy * hh * (sx > 0 ? 0.8 : 1.0);  // not a rectangle: a perspective-like quad
    p.outline.emplace_back(static_cast<int>(c.x + x * std::cos(a) - y * std::sin(a)),
                           static_cast<int>(c.y + x * std::sin(a) + y * std::cos(a)));
  }
  cv::fillConvexPoly(p.rgb, p.outline, cv::Scalar(200, 25, 20));
  cv::circle(p.rgb, cv::Point(static_cast<int>(c.x), static_cast<int>(c.y)), static_cast<int>(15 * scale),
             cv::Scalar(245, 245, 245), cv::FILLED);
  cv::rectangle(p.rgb, cv::Rect(3, 3, 6, 6), cv::Scalar(200, 25, 20), cv::FILLED);
  return p;
}

double distance_to(const std::vector<cv::Point>& contour, const Eigen::Vector2f& q) {
  double best = 1e9;
  for (const auto& c : contour) best = std::min(best, std::hypot(static_cast<double>(c.x - q.x()), static_cast<double>(c.y - q.y())));
  return best;
}
}  // namespace

class SampledVsDense : public ::testing::TestWithParam<std::tuple<double, int>> {};

TEST_P(SampledVsDense, AreaBoxOutlineOverlapAndPointsAgreeWithEveryPixel) {
  const auto [scale, budget] = GetParam();
  const Picture pic = picture(640, 480, scale);
  const cv::Rect roi;  // the whole image
  Segmenter dense, sampled;
  sampled.set_budget(budget);
  const auto d = dense.segment(pic.rgb, kRed, roi, 50, 2);
  const auto s = sampled.segment(pic.rgb, kRed, cv::Rect(), 50, 2);  // empty: search everything
  ASSERT_TRUE(d.found && s.found);
  ASSERT_TRUE(sampled.sampled());
  const int step = sampled.sampled_component().step();
  // The region's samples stay within the budget (four times it for the whole image, then the
  // component's own region); never every pixel of a large brick.
  const SampledComponent& c = sampled.sampled_component();
  EXPECT_LE(c.grid_cols() * c.grid_rows(), 4 * budget * 1.1);
  EXPECT_NEAR(s.pixel_count, d.pixel_count, 0.015 * d.pixel_count) << "step " << step;
  // Box sides: exact where a sampled line meets the extreme pixel, else within a step.
  EXPECT_LE(std::abs(s.bbox.x - d.bbox.x), step);
  EXPECT_LE(std::abs(s.bbox.y - d.bbox.y), step);
  EXPECT_LE(std::abs(s.bbox.br().x - d.bbox.br().x), step);
  EXPECT_LE(std::abs(s.bbox.br().y - d.bbox.br().y), step);
  // The overlap with the true polygon, and with one shifted by 10 px: as every pixel says.
  std::vector<cv::Point> shifted = pic.outline;
  for (auto& p : shifted) p += cv::Point(10, -4);
  // (0.02: a far brick's outline is short, a pixel there weighs more than the tracker needs.)
  const double tolerance = scale < 0.5 ? 0.02 : 0.01;
  EXPECT_NEAR(sampled.silhouette_iou(pic.outline), dense.silhouette_iou(pic.outline), tolerance);
  EXPECT_NEAR(sampled.silhouette_iou(shifted), dense.silhouette_iou(shifted), tolerance);
  EXPECT_GT(sampled.silhouette_iou(pic.outline), 0.97);
  // Every outline pixel lies on the dense outline (within a pixel: the dense contour is
  // 8-connected, a row's end can sit beside it).
  std::vector<Eigen::Vector2f> so, dense_outline;
  ASSERT_GT(sampled.outline(so), 40);
  dense.outline(dense_outline);
  std::vector<cv::Point> contour;
  for (const auto& q : dense_outline) contour.emplace_back(static_cast<int>(q.x()), static_cast<int>(q.y()));
  for (const auto& q : so) EXPECT_LE(distance_to(contour, q), 1.0) << q.transpose();
  // The points back-projected lie in the eroded component (the dense mask eroded by 2 px).
  cv::Mat mask, core;
  dense.full_mask(mask, pic.rgb.size());
  cv::erode(mask, core, cv::Mat(), cv::Point(-1, -1), 2, cv::BORDER_CONSTANT, cv::Scalar(0));
  const CameraIntrinsics cam{500, 500, 319.5, 239.5, 640, 480};
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.5f));
  Cloud cloud;
  const int n = sampled.back_project(depth, cam, 500, 0.2f, 10.0f, cloud);
  EXPECT_GT(n, budget >= 4096 ? 150 : 60);  // a smaller budget, fewer samples on the brick
  EXPECT_LE(n, 500);
  int outside = 0;
  for (const auto& p : cloud) {
    const int u = static_cast<int>(std::lround(cam.fx * p.x / p.z + cam.cx));
    const int v = static_cast<int>(std::lround(cam.fy * p.y / p.z + cam.cy));
    outside += core.at<uchar>(v, u) == 0;
  }
  // (The erosion is judged from the runs through each sample: exact on straight edges, a few
  // samples off near a corner.)
  EXPECT_LE(outside, std::max(1, n / 50));
  // The mask painted from the runs: nearly the dense one.
  cv::Mat painted;
  sampled.full_mask(painted, pic.rgb.size());
  cv::Mat both, either;
  cv::bitwise_and(mask, painted, both);
  cv::bitwise_or(mask, painted, either);
  EXPECT_GT(static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either), 0.95);
}

// A brick from far (scale 0.35: ~60 x 30 px) to filling much of the view (2.2), each budget.
INSTANTIATE_TEST_SUITE_P(ScalesAndBudgets, SampledVsDense,
                         ::testing::Combine(::testing::Values(0.35, 1.0, 2.2), ::testing::Values(1024, 4096)));

TEST(SampledSegmentation, TheCostDoesNotGrowWithTheRegion) {
  // The samples classified in a tracked region (the brick's box plus a margin), from a small to
  // a large brick: bounded by the budget.
  for (const double scale : {0.5, 1.0, 2.0, 2.5}) {
    const Picture pic = picture(640, 480, scale);
    Segmenter dense;
    const auto d = dense.segment(pic.rgb, kRed, cv::Rect(), 50);
    ASSERT_TRUE(d.found);
    const cv::Rect roi = cv::Rect(d.bbox.x - d.bbox.width / 3, d.bbox.y - d.bbox.height / 3, d.bbox.width * 5 / 3,
                                  d.bbox.height * 5 / 3) & cv::Rect(0, 0, 640, 480);
    Segmenter s;
    s.set_budget(2048);
    ASSERT_TRUE(s.segment(pic.rgb, kRed, roi, 50).found);
    const SampledComponent& c = s.sampled_component();
    EXPECT_LE(c.grid_cols() * c.grid_rows(), 2048 * 1.1) << scale;
    EXPECT_NEAR(s.last().pixel_count, d.pixel_count, 0.02 * d.pixel_count) << scale;
  }
}

TEST(SampledSegmentation, TheLargestComponentWinsAndNothingIsFoundWithoutTheColour) {
  cv::Mat rgb(120, 160, CV_8UC3, cv::Scalar(90, 100, 90));
  cv::rectangle(rgb, cv::Rect(10, 10, 20, 20), cv::Scalar(200, 20, 20), cv::FILLED);
  cv::rectangle(rgb, cv::Rect(80, 40, 40, 30), cv::Scalar(220, 10, 40), cv::FILLED);
  Segmenter s;
  s.set_budget(1200);  // step 4 over the whole image's 19,200 pixels at four times the budget
  const auto r = s.segment(rgb, kRed, cv::Rect(), 10);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.bbox, cv::Rect(80, 40, 40, 30));  // edges refined to the pixel
  EXPECT_EQ(r.pixel_count, 1200);
  EXPECT_FALSE(s.segment(rgb, Brick::mbzirc("blue").hsv, cv::Rect(), 10).found);
  EXPECT_FALSE(s.segment(rgb, kRed, cv::Rect(), 5000).found);
  EXPECT_THROW(s.set_budget(-1), std::invalid_argument);
}

TEST(SampledSegmentation, APlateInsideTheBrickIsFilledAndItsEdgesAreNotTheOutline) {
  cv::Mat rgb(200, 200, CV_8UC3, cv::Scalar(90, 100, 90));
  cv::rectangle(rgb, cv::Rect(40, 50, 120, 90), cv::Scalar(200, 20, 20), cv::FILLED);
  cv::rectangle(rgb, cv::Rect(70, 70, 50, 40), cv::Scalar(250, 250, 250), cv::FILLED);  // the plate
  Segmenter s;
  s.set_budget(1000);
  const auto r = s.segment(rgb, kRed, cv::Rect(20, 30, 160, 130), 10);
  ASSERT_TRUE(r.found);
  // The area from the sampled lines: within a step of each side (a step of 4.625 px here).
  EXPECT_NEAR(r.pixel_count, 120 * 90, 0.02 * 120 * 90);
  std::vector<Eigen::Vector2f> outline;
  s.outline(outline);
  for (const auto& q : outline) {
    const bool on_edge = q.x() == 40 || q.x() == 159 || q.y() == 50 || q.y() == 139;
    EXPECT_TRUE(on_edge) << q.transpose();
  }
  // In order around the component: every side keeps its share of an even sub-sampling (the
  // refinement takes every k-th pixel), which an order by rows (left, right, left, ...) would not.
  for (const size_t stride : {2u, 3u}) {
    int left = 0, right = 0, top = 0, bottom = 0;
    for (size_t k = 0; k < outline.size(); k += stride) {
      left += outline[k].x() == 40;
      right += outline[k].x() == 159;
      top += outline[k].y() == 50;
      bottom += outline[k].y() == 139;
    }
    EXPECT_GT(std::min({left, right, top, bottom}), 3) << "stride " << stride;
    EXPECT_LE(std::abs(left - right), 2) << "stride " << stride;
    EXPECT_LE(std::abs(top - bottom), 2) << "stride " << stride;
  }
  cv::Mat depth(200, 200, CV_32FC1, cv::Scalar(2.0f));
  Cloud cloud;
  EXPECT_GT(s.back_project(depth, CameraIntrinsics{100, 100, 99.5, 99.5, 200, 200}, 0, 0.2f, 10.0f, cloud), 0);
}
