#include "brickfit/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace brickfit {

namespace {
void require_positive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("CameraIntrinsics.") + name +
                                ": expected a finite positive number, got " + std::to_string(value));
  }
}
}  // namespace

void CameraIntrinsics::validate() const {
  require_positive("fx", fx);
  require_positive("fy", fy);
  require_positive("width", width);
  require_positive("height", height);
  if (!std::isfinite(cx)) throw std::invalid_argument("CameraIntrinsics.cx: expected a finite number");
  if (!std::isfinite(cy)) throw std::invalid_argument("CameraIntrinsics.cy: expected a finite number");
}

}  // namespace brickfit
