#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "brickfit/colour_table.hpp"
#include "brickfit/segmentation.hpp"

using namespace brickfit;

namespace {
cv::Mat two_blobs() {
  cv::Mat rgb(120, 160, CV_8UC3, cv::Scalar(90, 100, 90));
  cv::rectangle(rgb, cv::Rect(10, 10, 20, 20), cv::Scalar(200, 20, 20), cv::FILLED);  // 400 px
  cv::rectangle(rgb, cv::Rect(80, 40, 40, 30), cv::Scalar(220, 10, 40), cv::FILLED);  // 1200 px, hue ~354 deg
  cv::rectangle(rgb, cv::Rect(40, 90, 60, 25), cv::Scalar(20, 200, 20), cv::FILLED);  // green
  return rgb;
}
}  // namespace

TEST(Segmentation, PicksTheLargestRedComponentAcrossTheHueWrap) {
  Segmenter s;
  const auto r = s.segment(two_blobs(), Brick::mbzirc("red").hsv, cv::Rect(), 10);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.pixel_count, 1200);
  EXPECT_EQ(r.bbox, cv::Rect(80, 40, 40, 30));
}

TEST(Segmentation, RegionOfInterestRestrictsTheSearchAndKeepsImageCoordinates) {
  Segmenter s;
  const auto r = s.segment(two_blobs(), Brick::mbzirc("red").hsv, cv::Rect(0, 0, 50, 50), 10);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.pixel_count, 400);
  EXPECT_EQ(r.bbox, cv::Rect(10, 10, 20, 20));
  cv::Mat mask;
  s.full_mask(mask, cv::Size(160, 120));
  EXPECT_EQ(cv::countNonZero(mask), 400);
  EXPECT_EQ(mask.at<uchar>(15, 15), 255);
}

TEST(Segmentation, OtherColoursAndTooSmallComponents) {
  Segmenter s;
  const auto green = s.segment(two_blobs(), Brick::mbzirc("green").hsv, cv::Rect(), 10);
  ASSERT_TRUE(green.found);
  EXPECT_EQ(green.pixel_count, 1500);
  EXPECT_FALSE(s.segment(two_blobs(), Brick::mbzirc("red").hsv, cv::Rect(), 5000).found);
  EXPECT_FALSE(s.segment(two_blobs(), Brick::mbzirc("blue").hsv, cv::Rect(), 10).found);
}

TEST(Segmentation, BackProjectionSkipsHolesAndSubsamples) {
  Segmenter s;
  ASSERT_TRUE(s.segment(two_blobs(), Brick::mbzirc("red").hsv, cv::Rect(), 10).found);
  cv::Mat depth(120, 160, CV_32FC1, cv::Scalar(2.0f));
  depth(cv::Rect(80, 40, 40, 10)).setTo(std::numeric_limits<float>::quiet_NaN());  // 400 px hole
  depth(cv::Rect(80, 50, 40, 5)).setTo(0.0f);                                         // 200 px no data
  CameraIntrinsics cam{100, 100, 79.5, 59.5, 160, 120};
  Cloud cloud;
  EXPECT_EQ(s.back_project(depth, cam, 0, 0.2f, 10.0f, cloud), 600);
  for (const auto& p : cloud) {
    EXPECT_FLOAT_EQ(p.z, 2.0f);
    EXPECT_GE(p.x, (80 - 79.5f) * 2.0f / 100 - 1e-6f);
  }
  const int n = s.back_project(depth, cam, 100, 0.2f, 10.0f, cloud);
  // The grid's stride comes from the component's size (1200 px for 100 points: every 4th
  // pixel both ways, 75 samples) and half of those pixels have no depth.
  EXPECT_GT(n, 25);
  EXPECT_LE(n, 100);
}

// The lookup table classifies every colour as OpenCV's RGB->HSV conversion and the window do,
// so segmenting with it or with the conversion gives the same component, pixel for pixel.
TEST(Segmentation, TheColourTableClassifiesEveryPixelAsTheHsvConversion) {
  cv::Mat rgb(240, 320, CV_8UC3);
  cv::randu(rgb, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::rectangle(rgb, cv::Rect(100, 80, 60, 40), cv::Scalar(200, 30, 25), cv::FILLED);  // a red patch
  for (const HsvRange& range : {Brick::mbzirc("red").hsv, Brick::mbzirc("blue").hsv, HsvRange{170, 8, 120, 255, 20, 255},
                                HsvRange{0, 179, 0, 255, 0, 255}}) {
    Segmenter by_table, by_hsv;
    by_hsv.set_colour_table(false);
    const SegmentationResult a = by_table.segment(rgb, range, cv::Rect(), 1, 0);
    const SegmentationResult b = by_hsv.segment(rgb, range, cv::Rect(), 1, 0);
    ASSERT_EQ(a.found, b.found);
    EXPECT_EQ(a.pixel_count, b.pixel_count);
    EXPECT_EQ(a.bbox, b.bbox);
    cv::Mat ma, mb;
    by_table.full_mask(ma, rgb.size());
    by_hsv.full_mask(mb, rgb.size());
    EXPECT_EQ(cv::countNonZero(ma != mb), 0);
  }
  // Every colour, through the table and through the conversion.
  cv::Mat all(4096, 4096, CV_8UC3), hsv, in, wrap;
  for (int i = 0; i < (1 << 24); ++i) {
    all.at<cv::Vec3b>(i >> 12, i & 4095) = cv::Vec3b(static_cast<uchar>(i >> 16), static_cast<uchar>(i >> 8), static_cast<uchar>(i));
  }
  const HsvRange red = Brick::mbzirc("red").hsv;
  cv::cvtColor(all, hsv, cv::COLOR_RGB2HSV);
  cv::inRange(hsv, cv::Scalar(red.hue_min, red.sat_min, red.val_min), cv::Scalar(179, red.sat_max, red.val_max), in);
  cv::inRange(hsv, cv::Scalar(0, red.sat_min, red.val_min), cv::Scalar(red.hue_max, red.sat_max, red.val_max), wrap);
  cv::bitwise_or(in, wrap, in);
  const auto table = ColourTable::of(red);
  int differ = 0;
  for (int i = 0; i < (1 << 24); ++i) {
    const cv::Vec3b c = all.at<cv::Vec3b>(i >> 12, i & 4095);
    differ += table->contains(c[0], c[1], c[2]) != (in.at<uchar>(i >> 12, i & 4095) != 0);
  }
  EXPECT_EQ(differ, 0);
}
