// 10,000 Tracker::update calls on ray-cast frames (kf mode, a brick that comes and goes),
// for LeakSanitizer or valgrind to count what is lost: `make leak-check` runs it from the
// sanitizer build, where LeakSanitizer reports any leak at exit and fails the run.
// Not a test (it takes a while under ASan): a benchmark-style check. Prints what it did;
// LEAK_CHECK_VERBOSE=1 also prints each invalid frame's status.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "brickfit/tracker.hpp"
#include "brickfit/testing/synthetic.hpp"

using namespace brickfit;

int main(int argc, char** argv) {
  const int updates = argc > 1 ? std::atoi(argv[1]) : 10000;
  const Brick brick = Brick::mbzirc("red");
  const CameraIntrinsics camera;
  Eigen::Isometry3d T_world_camera;
  std::vector<test::Frame> frames;
  for (unsigned k = 0; k < 8; ++k) frames.push_back(test::thesis_frame(brick, 0.3 + 0.02 * k, 1.0, 0.0015, k, &T_world_camera));
  // An empty frame now and then: the track is lost and re-initialised.
  test::Frame empty = frames[0];
  empty.rgb = frames[0].rgb.clone();  // cv::Mat copies share their pixels
  empty.rgb.setTo(cv::Scalar(90, 90, 90));
  Tracker tracker(camera, brick);
  int valid = 0, reinitialised = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < updates; ++i) {
    const test::Frame& f = (i % 500 == 499) ? empty : frames[static_cast<size_t>(i) % frames.size()];
    const Estimate e = tracker.update(f.rgb, f.depth, &T_world_camera, i / 30.0);
    valid += e.valid;
    if (std::getenv("LEAK_CHECK_VERBOSE") && !e.valid) std::printf("%d %s\n", i, status_name(e.status).c_str());
    reinitialised += e.reinitialized;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%d updates (%d valid, %d re-initialisations) in %.1f s\n", updates, valid, reinitialised, s);
  return valid > 0 ? 0 : 1;
}
