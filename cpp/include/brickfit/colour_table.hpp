// Colour classification at memory speed: one lookup per pixel in a table over all 2^24 RGB
// colours (one bit each, 2 MB), built once per HSV window by the very conversion and test the
// thesis's segmentation applies per pixel (OpenCV's 8-bit RGB->HSV, then the window), so it
// classifies every pixel exactly as they do, without converting the image.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "brickfit/brick.hpp"

namespace brickfit {

class ColourTable {
 public:
  static constexpr std::uint32_t kAllOut = 0, kAllIn = 1, kMixed = 2;  // a block's code
  // The table of `range`, built on first use (about 0.1 s) and shared by every caller that
  // asks for the same window (thread-safe).
  static std::shared_ptr<const ColourTable> of(const HsvRange& range);

  // The table's arrays by raw pointer, for loops that write bytes (through which the compiler
  // must assume the table's members change, and reload them at every pixel).
  // The block (8 x 8 x 8 colours) that a colour lies in: 15 bits, (r, g, b) >> 3.
  static std::uint32_t block_of(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    return (std::uint32_t{r} >> 3 << 10) | (std::uint32_t{g} >> 3 << 5) | (std::uint32_t{b} >> 3);
  }

  struct View {
    const std::uint8_t* blocks;
    const std::uint64_t* bits;
    // Block k's 2-bit code: kAllOut, kAllIn or kMixed.
    std::uint32_t block_code(std::uint32_t k) const { return (blocks[k >> 2] >> ((k & 3) * 2)) & 3u; }
    bool contains(std::uint8_t r, std::uint8_t g, std::uint8_t b) const {
      // Most colours lie in a block of 8 x 8 x 8 that is wholly in or wholly out of the
      // window: the block's 2-bit code (8 KB for all blocks, cache-resident) answers; only
      // colours in a block that the window's border crosses read the 2 MB of bits.
      const std::uint32_t code = block_code(block_of(r, g, b));
      if (code != kMixed) return code == kAllIn;
      const std::uint32_t i = (std::uint32_t{r} << 16) | (std::uint32_t{g} << 8) | b;
      return (bits[i >> 6] >> (i & 63)) & 1u;
    }
  };
  View view() const { return {blocks_.data(), bits_.data()}; }
  bool contains(std::uint8_t r, std::uint8_t g, std::uint8_t b) const { return view().contains(r, g, b); }
  const HsvRange& range() const { return range_; }

  explicit ColourTable(const HsvRange& range);  // use of(): it shares

 private:
  HsvRange range_;
  std::vector<std::uint64_t> bits_;   // 2^24 bits: colour (r << 16 | g << 8 | b) in the window
  std::vector<std::uint8_t> blocks_;  // 2^15 blocks (r, g, b >> 3), 2 bits each: kAllOut, kAllIn, kMixed
};

bool same_window(const HsvRange& a, const HsvRange& b);

// The thesis's per-pixel test, on a whole image: `rgb` (CV_8UC3, RGB) converted to OpenCV's
// 8-bit HSV into `hsv`, and `out` (CV_8UC1) 255 where the pixel is in the window; `wrap` is the
// second window's scratch when the hue wraps around 0. The outputs may be views of the right
// size (then nothing is allocated). Both the segmenter's conversion path and the colour table
// classify with it.
void hsv_window_mask(const cv::Mat& rgb, const HsvRange& range, cv::Mat& hsv, cv::Mat& wrap, cv::Mat& out);

}  // namespace brickfit
