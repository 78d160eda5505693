#include "brickfit/brick.hpp"

#include <cmath>
#include <stdexcept>

namespace brickfit {

namespace {
void require_in(const char* name, int value, int lo, int hi) {
  if (value < lo || value > hi) {
    throw std::invalid_argument(std::string("HsvRange.") + name + ": expected an integer in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(value));
  }
}
void require_positive(const char* name, double value, const char* unit) {
  if (!(value > 0.0 && value <= 100.0)) {  // NaN fails too
    throw std::invalid_argument(std::string("Brick.") + name + ": expected a positive " + unit +
                                ", at most 100, got " + std::to_string(value));
  }
}
}  // namespace

void HsvRange::validate() const {
  require_in("hue_min", hue_min, 0, 179);
  require_in("hue_max", hue_max, 0, 179);
  require_in("sat_min", sat_min, 0, 255);
  require_in("sat_max", sat_max, 0, 255);
  require_in("val_min", val_min, 0, 255);
  require_in("val_max", val_max, 0, 255);
  if (sat_min > sat_max) throw std::invalid_argument("HsvRange: sat_min must not exceed sat_max");
  if (val_min > val_max) throw std::invalid_argument("HsvRange: val_min must not exceed val_max");
}

void Brick::validate() const {
  require_positive("length", length, "size in metres");
  require_positive("width", width, "size in metres");
  require_positive("height", height, "size in metres");
  require_positive("mass", mass, "mass in kg");
  hsv.validate();
}

const char* const kColourNames[4] = {"red", "green", "blue", "orange"};

Brick Brick::mbzirc(const std::string& colour) {
  // Sizes and masses: MBZIRC 2020 challenge 2 (docs/bricks_and_sensor.md). Hue windows are OpenCV hue
  // (degrees / 2) around each colour, wide enough for shading but disjoint from each other.
  Brick b;
  b.name = colour;
  b.width = 0.20;
  b.height = 0.20;
  if (colour == "red") {
    b.length = 0.30;
    b.mass = 1.0;
    b.hsv = {170, 8, 120, 255, 50, 255};
  } else if (colour == "green") {
    b.length = 0.60;
    b.mass = 1.0;
    b.hsv = {45, 85, 120, 255, 50, 255};
  } else if (colour == "blue") {
    b.length = 1.20;
    b.mass = 1.5;
    b.hsv = {100, 130, 120, 255, 50, 255};
  } else if (colour == "orange") {
    b.length = 1.80;
    b.mass = 2.0;
    b.hsv = {10, 22, 120, 255, 50, 255};
  } else {
    throw std::invalid_argument("colour: expected one of 'red', 'green', 'blue', 'orange', got '" +
                                colour + "'");
  }
  return b;
}

}  // namespace brickfit
