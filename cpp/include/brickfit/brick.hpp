// Brick geometry and colour (MBZIRC 2020 challenge 2 bricks, docs/bricks_and_sensor.md).
#pragma once

#include <string>

namespace brickfit {

// A hue/saturation/value window in OpenCV's 8-bit HSV (H in [0, 180), S and V in [0, 255]).
// When hue_min > hue_max the window wraps around 0, as red does.
// The defaults are the red brick's window (Brick::mbzirc("red")).
struct HsvRange {
  int hue_min = 170;
  int hue_max = 8;
  int sat_min = 120;
  int sat_max = 255;
  int val_min = 50;
  int val_max = 255;

  bool wraps() const { return hue_min > hue_max; }
  void validate() const;  // throws std::invalid_argument naming the field
};

// The brick frame: origin at the brick's centre, x along its length, y along its width,
// z along its height. Sizes in metres, mass in kilograms.
struct Brick {
  std::string name = "red";
  double length = 0.30;
  double width = 0.20;
  double height = 0.20;
  double mass = 1.0;
  HsvRange hsv;

  void validate() const;  // throws std::invalid_argument naming the field

  // The MBZIRC brick of that colour: one of kColourNames.
  static Brick mbzirc(const std::string& colour);
};

extern const char* const kColourNames[4];  // "red", "green", "blue", "orange"

}  // namespace brickfit
