#include "brickfit/colour_table.hpp"

#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

namespace brickfit {

bool same_window(const HsvRange& a, const HsvRange& b) {
  return std::tie(a.hue_min, a.hue_max, a.sat_min, a.sat_max, a.val_min, a.val_max) ==
         std::tie(b.hue_min, b.hue_max, b.sat_min, b.sat_max, b.val_min, b.val_max);
}

void hsv_window_mask(const cv::Mat& rgb, const HsvRange& range, cv::Mat& hsv, cv::Mat& wrap, cv::Mat& out) {
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  if (range.wraps()) {
    // Red wraps around hue 0: [hue_min, 179] or [0, hue_max].
    cv::inRange(hsv, cv::Scalar(range.hue_min, range.sat_min, range.val_min),
                cv::Scalar(179, range.sat_max, range.val_max), out);
    cv::inRange(hsv, cv::Scalar(0, range.sat_min, range.val_min),
                cv::Scalar(range.hue_max, range.sat_max, range.val_max), wrap);
    cv::bitwise_or(out, wrap, out);
  } else {
    cv::inRange(hsv, cv::Scalar(range.hue_min, range.sat_min, range.val_min),
                cv::Scalar(range.hue_max, range.sat_max, range.val_max), out);
  }
}

ColourTable::ColourTable(const HsvRange& range) : range_(range), bits_((1u << 24) / 64, 0) {
  range.validate();
  // All colours with the same red value at once: a 256 x 256 image of (r, g, b), converted and
  // tested by the function the segmenter's HSV path calls.
  cv::Mat rgb(256, 256, CV_8UC3), hsv, in, wrap;
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g) {
      auto* row = rgb.ptr<cv::Vec3b>(g);
      for (int b = 0; b < 256; ++b) row[b] = cv::Vec3b(static_cast<uchar>(r), static_cast<uchar>(g), static_cast<uchar>(b));
    }
    hsv_window_mask(rgb, range, hsv, wrap, in);
    for (int g = 0; g < 256; ++g) {
      const uchar* row = in.ptr<uchar>(g);
      for (int b = 0; b < 256; ++b) {
        if (!row[b]) continue;
        const std::uint32_t i = (static_cast<std::uint32_t>(r) << 16) | (static_cast<std::uint32_t>(g) << 8) |
                                static_cast<std::uint32_t>(b);
        bits_[i >> 6] |= std::uint64_t{1} << (i & 63);
      }
    }
  }
  // Each block's code from its 512 colours' bits.
  blocks_.assign((1u << 15) / 4, 0);
  for (std::uint32_t k = 0; k < (1u << 15); ++k) {
    const std::uint32_t r0 = (k >> 10) << 3, g0 = ((k >> 5) & 31) << 3, b0 = (k & 31) << 3;
    int in_count = 0;
    for (std::uint32_t r = r0; r < r0 + 8; ++r) {
      for (std::uint32_t g = g0; g < g0 + 8; ++g) {
        const std::uint32_t i = (r << 16) | (g << 8) | b0;  // 8 blues: 8 bits of one word
        in_count += __builtin_popcountll((bits_[i >> 6] >> (i & 63)) & 0xffu);
      }
    }
    const std::uint32_t code = in_count == 0 ? kAllOut : in_count == 512 ? kAllIn : kMixed;
    blocks_[k >> 2] |= static_cast<std::uint8_t>(code << ((k & 3) * 2));
  }
}

std::shared_ptr<const ColourTable> ColourTable::of(const HsvRange& range) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const ColourTable>> tables;
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& t : tables) {
    if (same_window(t->range(), range)) return t;
  }
  tables.push_back(std::make_shared<const ColourTable>(range));
  return tables.back();
}

}  // namespace brickfit
