// The one-pass labeller of every colour (colour_labeller.hpp) against per-colour tables and
// against OpenCV's connected components, on pictures whose truth is known.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "brickfit/colour_labeller.hpp"

using namespace brickfit;

namespace {
std::vector<HsvRange> mbzirc_windows() {
  std::vector<HsvRange> w;
  for (const char* c : kColourNames) w.push_back(Brick::mbzirc(c).hsv);
  return w;
}
const cv::Scalar kRed(217, 20, 20), kGreen(25, 178, 38), kBlue(25, 64, 217), kOrange(230, 120, 20);
const cv::Scalar kGrey(110, 112, 105);
}  // namespace

TEST(ColourLabeller, ClassifiesEveryColourAsItsOwnTableDoes) {
  const ColourLabeller labeller(mbzirc_windows());
  std::vector<std::shared_ptr<const ColourTable>> tables;
  for (const auto& w : mbzirc_windows()) tables.push_back(ColourTable::of(w));
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  int coloured = 0;
  for (int n = 0; n < 200000; ++n) {
    const auto r = static_cast<std::uint8_t>(byte(rng)), g = static_cast<std::uint8_t>(byte(rng)),
               b = static_cast<std::uint8_t>(byte(rng));
    int expected = 0;
    for (std::size_t c = 0; c < tables.size() && !expected; ++c) {
      if (tables[c]->contains(r, g, b)) expected = static_cast<int>(c) + 1;
    }
    coloured += expected != 0;
    ASSERT_EQ(labeller.classify(r, g, b), expected) << int(r) << " " << int(g) << " " << int(b);
  }
  EXPECT_GT(coloured, 1000);  // the test saw every kind of answer, not only "none"
}

TEST(ColourLabeller, FindsEveryComponentOfEveryColourWithItsSamplesAndBox) {
  cv::Mat rgb(480, 640, CV_8UC3, kGrey);
  cv::rectangle(rgb, cv::Rect(40, 40, 100, 60), kRed, cv::FILLED);
  cv::rectangle(rgb, cv::Rect(300, 50, 60, 60), kRed, cv::FILLED);     // a second red one
  cv::rectangle(rgb, cv::Rect(40, 200, 200, 40), kGreen, cv::FILLED);
  cv::rectangle(rgb, cv::Rect(240, 200, 100, 40), kBlue, cv::FILLED);  // touches the green one
  cv::rectangle(rgb, cv::Rect(400, 300, 180, 50), kOrange, cv::FILLED);
  cv::rectangle(rgb, cv::Rect(600, 10, 2, 2), kRed, cv::FILLED);       // a speck: dropped
  ColourLabeller labeller(mbzirc_windows());
  for (int step : {1, 2, 4}) {
    ASSERT_EQ(labeller.label(rgb, step, 20), 5) << step;
    const auto& comps = labeller.components();
    // largest first: green 200x40, orange 180x50 (9000) > green 8000 ...
    std::vector<int> colours;
    for (const auto& c : comps) colours.push_back(c.colour);
    EXPECT_EQ(colours, (std::vector<int>{3, 1, 0, 2, 0})) << step;
    // The green one: 200 x 40 pixels, so (200 / step) x (40 / step) samples, its box exact.
    EXPECT_EQ(comps[1].samples, (200 / step) * (40 / step)) << step;
    EXPECT_EQ(comps[1].bbox, cv::Rect(40, 200, 200, 40)) << step;
    // 50 rows: at step 4 the samples are rows 302, 306, ..., 346, whose cells end at row 347
    EXPECT_EQ(comps[0].bbox, cv::Rect(400, 300, 180, step == 4 ? 48 : 50)) << step;
    int runs = 0;
    for (const auto& c : comps) runs += c.run_count;
    EXPECT_EQ(runs, static_cast<int>(labeller.runs().size()));
  }
}

TEST(ColourLabeller, AgreesWithOpenCvsComponentsOnRandomBlobs) {
  std::mt19937 rng(3);
  ColourLabeller labeller({Brick::mbzirc("red").hsv});
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat rgb(120, 160, CV_8UC3, kGrey);
    std::uniform_int_distribution<int> x(0, 159), y(0, 119), r(2, 12);
    for (int k = 0; k < 25; ++k) cv::circle(rgb, {x(rng), y(rng)}, r(rng), kRed, cv::FILLED);
    cv::Mat mask, labels, stats, centroids;
    cv::inRange(rgb, kRed, kRed, mask);
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
    std::vector<int> areas;
    for (int i = 1; i < n; ++i) areas.push_back(stats.at<int>(i, cv::CC_STAT_AREA));
    std::sort(areas.rbegin(), areas.rend());
    labeller.label(rgb, 1, 1);
    std::vector<int> ours;
    for (const auto& c : labeller.components()) ours.push_back(c.samples);
    EXPECT_EQ(ours, areas) << trial;
  }
}

TEST(ColourLabeller, BackProjectsSamplesAndMarksTheBorderAndDepthSteps) {
  cv::Mat rgb(100, 100, CV_8UC3, kGrey);
  cv::rectangle(rgb, cv::Rect(20, 20, 40, 40), kRed, cv::FILLED);
  cv::Mat depth(100, 100, CV_32FC1, cv::Scalar(2.0f));
  depth(cv::Rect(20, 20, 40, 20)).setTo(1.0f);  // the top half nearer: a step in depth at row 40
  depth.at<float>(31, 31) = std::nanf("");      // a hole (at a sample: odd pixels)
  CameraIntrinsics cam{100.0, 100.0, 49.5, 49.5, 100, 100};
  ColourLabeller labeller({Brick::mbzirc("red").hsv});
  ASSERT_EQ(labeller.label(rgb, 2, 1), 1);
  std::vector<float> xyz;
  std::vector<std::uint8_t> interior;
  std::vector<std::int32_t> pixels;
  std::vector<float> normals;
  const int n = labeller.points(0, depth, cam, 0.3f, 4.0f, 0.05f, 0.0f, xyz, interior, pixels, normals);
  EXPECT_EQ(n, 20 * 20 - 1);  // every sample but the hole
  int inner = 0, normal_count = 0;
  for (int k = 0; k < n; ++k) {
    const int u = pixels[k] % 100, v = pixels[k] / 100;
    const float z = depth.at<float>(v, u);
    EXPECT_FLOAT_EQ(xyz[3 * k + 2], z);
    EXPECT_NEAR(xyz[3 * k], (u - 49.5f) * z / 100.0f, 1e-5f);
    const bool edge = u <= 21 || u >= 58 || v <= 21 || v >= 58 || v == 39 || v == 41;
    const bool next_to_hole = std::abs(u - 31) + std::abs(v - 31) == 2 && (u == 31 || v == 31);
    EXPECT_EQ(interior[k] != 0, !edge && !next_to_hole) << u << " " << v;
    // a fronto-parallel plane: the normal is -z (towards the camera), or zero where the reach
    // leaves the component or crosses the step in depth
    const float nz = normals[3 * k + 2];
    EXPECT_TRUE(std::abs(nz + 1.0f) < 1e-4f || (nz == 0.0f && normals[3 * k] == 0.0f)) << u << " " << v;
    if (!interior[k]) {
      EXPECT_EQ(nz, 0.0f);
    }
    normal_count += nz != 0.0f;
    inner += interior[k];
  }
  EXPECT_GT(inner, 200);
  EXPECT_GT(normal_count, 100);  // 14 x 14 samples at least 3 from the border, less those whose reach crosses the step
  EXPECT_THROW(labeller.points(1, depth, cam, 0.3f, 4.0f, 0.05f, 0.0f, xyz, interior, pixels, normals), std::invalid_argument);
  EXPECT_THROW(labeller.points(0, depth(cv::Rect(0, 0, 50, 50)).clone(), cam, 0.3f, 4.0f, 0.05f, 0.0f, xyz, interior, pixels,
                               normals),
               std::invalid_argument);
  EXPECT_THROW(ColourLabeller(std::vector<HsvRange>{}), std::invalid_argument);
  EXPECT_THROW(labeller.label(rgb, 0, 1), std::invalid_argument);
}

TEST(ColourLabeller, OddSizesAndStepsStayInsideTheImage) {
  ColourLabeller labeller({Brick::mbzirc("red").hsv});
  CameraIntrinsics cam;
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 1), cv::Size(1, 5), cv::Size(3, 3), cv::Size(7, 9),
                              cv::Size(65, 3), cv::Size(641, 481)}) {
    cv::Mat rgb(size, CV_8UC3, kRed), depth(size, CV_32FC1, cv::Scalar(1.0f));
    cam.width = size.width, cam.height = size.height, cam.cx = size.width / 2.0, cam.cy = size.height / 2.0;
    for (int step : {1, 2, 3, 4, 7, 63, 64}) {
      const int n = labeller.label(rgb, step, 1);
      const int off = step / 2;
      const bool any_sample = off < size.width && off < size.height;
      ASSERT_EQ(n, any_sample ? 1 : 0) << size << " step " << step;
      if (!n) continue;
      const auto& c = labeller.components()[0];
      EXPECT_GE(c.bbox.x, 0);
      EXPECT_GE(c.bbox.y, 0);
      EXPECT_LE(c.bbox.x + c.bbox.width, size.width);
      EXPECT_LE(c.bbox.y + c.bbox.height, size.height);
      std::vector<float> xyz, normals;
      std::vector<std::uint8_t> interior;
      std::vector<std::int32_t> pixels;
      const int m = labeller.points(0, depth, cam, 0.1f, 5.0f, 0.05f, 0.0f, xyz, interior, pixels, normals);
      EXPECT_EQ(m, c.samples);
      for (int p : pixels) EXPECT_LT(p, size.area());
    }
  }
}
