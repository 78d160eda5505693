// Heap allocations per kf update in steady state, counted by interposing the C allocator
// (malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign: operator new, OpenCV's
// fastMalloc and Eigen's aligned allocator all end there) while a flag is set. Its own
// executable (the interposed allocator would fight a sanitizer's): not built with
// BRICKFIT_SANITIZE. Each stage is counted alone, on the tracker's own data, after warm-up;
// BRICKFIT_ALLOCATIONS_JSON=path writes the figures (bench/allocations.py reports them).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "brickfit/icp.hpp"
#include "brickfit/instrument.hpp"
#include "brickfit/model.hpp"
#include "brickfit/refine.hpp"
#include "brickfit/segmentation.hpp"
#include "brickfit/testing/synthetic.hpp"
#include "brickfit/tracker.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations[4];  // by brickfit::instrument::Library
thread_local bool t_counted_thread = false;  // the thread that runs the counted calls
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) {
    // Another thread's allocation while the counted calls run: OpenCV's worker pool (its
    // parallel_for inside cvtColor, connectedComponents...), so OpenCV's.
    const int library = t_counted_thread ? static_cast<int>(brickfit::instrument::current_library)
                                         : static_cast<int>(brickfit::instrument::Library::opencv);
    g_allocations[library].fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}
void* memalign(size_t alignment, size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  note();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

using namespace brickfit;

namespace {
// Allocations per call of f, over `calls` calls, by library: brickfit's own, PCL's, OpenCV's, Eigen's.
struct Counts {
  double own = 0, pcl = 0, opencv = 0, eigen = 0;
  double total() const { return own + pcl + opencv + eigen; }
};
Counts count(int calls, const std::function<void(int)>& f) {
  for (auto& a : g_allocations) a = 0;
  t_counted_thread = true;
  g_counting = true;
  for (int i = 0; i < calls; ++i) f(i);
  g_counting = false;
  return {static_cast<double>(g_allocations[0]) / calls, static_cast<double>(g_allocations[1]) / calls,
          static_cast<double>(g_allocations[2]) / calls, static_cast<double>(g_allocations[3]) / calls};
}
double per_call(int calls, const std::function<void(int)>& f) { return count(calls, f).total(); }

struct Steady {
  Brick brick = Brick::mbzirc("red");
  CameraIntrinsics camera;
  Eigen::Isometry3d T_world_camera;
  std::vector<test::Frame> frames;
  Steady() {
    for (unsigned k = 0; k < 8; ++k) {
      frames.push_back(test::thesis_frame(brick, 0.3 + 0.02 * k, 1.0, 0.0015, k, &T_world_camera));
    }
  }
  const test::Frame& frame(int i) const { return frames[static_cast<size_t>(i) % frames.size()]; }
};

std::map<std::string, double>& report() {
  static std::map<std::string, double> r;
  return r;
}

class AllocationReport : public ::testing::Environment {
 public:
  void TearDown() override {
    for (const auto& [k, v] : report()) std::printf("allocations per call, %s: %.2f\n", k.c_str(), v);
    const char* path = std::getenv("BRICKFIT_ALLOCATIONS_JSON");
    if (!path) return;
    FILE* f = std::fopen(path, "w");
    if (!f) return;
    std::fprintf(f, "{");
    bool first = true;
    for (const auto& [k, v] : report()) {
      std::fprintf(f, "%s\"%s\": %.3f", first ? "" : ", ", k.c_str(), v);
      first = false;
    }
    std::fprintf(f, "}\n");
    std::fclose(f);
  }
};
const auto* const kReport = ::testing::AddGlobalTestEnvironment(new AllocationReport);
}  // namespace

TEST(Allocations, TheCounterSeesTheAllocatorsThatTheCoreUses) {
  EXPECT_GE(per_call(10, [](int) { std::vector<int> v(100); }), 1.0);
  EXPECT_GE(per_call(10, [](int) { cv::Mat m(50, 50, CV_8UC1); }), 1.0);
  EXPECT_EQ(per_call(10, [](int) {}), 0.0);
}

TEST(Allocations, SteadyStateKfUpdates) {
  const Steady s;
  Tracker tracker(s.camera, s.brick);
  int frame = 0;
  for (; frame < 60; ++frame) tracker.update(s.frame(frame).rgb, s.frame(frame).depth, &s.T_world_camera, frame / 30.0);
  int valid = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Counts update = count(100, [&](int) {
    const Estimate e = tracker.update(s.frame(frame).rgb, s.frame(frame).depth, &s.T_world_camera, frame / 30.0);
    valid += e.valid;
    T = e.T_camera_brick_fit;
    ++frame;
  });
  ASSERT_EQ(valid, 100);  // steady state: every frame tracked
  report()["kf_update_brickfit"] = update.own;
  report()["kf_update_pcl"] = update.pcl;
  report()["kf_update_opencv"] = update.opencv;
  report()["kf_update_eigen"] = update.eigen;
  // brickfit's own code allocates nothing once warm; the libraries it calls may (Eigen's
  // Umeyama SVD its temporaries, OpenCV's convex hull), and are reported
  // (bench/allocations.py), not asserted.
  EXPECT_EQ(update.own, 0.0);

  // The stages alone, on the tracker's own last data, in steady state (buffers warm).
  Segmenter seg;
  Cloud scene;
  std::vector<Eigen::Vector2f> outline;
  const HsvRange hsv = s.brick.hsv;
  for (int i = 0; i < 10; ++i) {
    seg.segment(s.frame(i).rgb, hsv, cv::Rect(), 50, 2);
    seg.back_project(s.frame(i).depth, s.camera, 500, 0.2f, 10.0f, scene);
    seg.outline(outline);
  }
  report()["segment_whole_frame"] = per_call(20, [&](int i) { seg.segment(s.frame(i).rgb, hsv, cv::Rect(), 50, 2); });
  report()["back_project"] =
      per_call(20, [&](int i) { seg.back_project(s.frame(i).depth, s.camera, 500, 0.2f, 10.0f, scene); });
  report()["outline"] = per_call(20, [&](int) { seg.outline(outline); });

  auto model = std::make_shared<Cloud>();
  model->reserve(4096);
  ModelInfo info = generate_model(s.brick, T, ModelConfig{}, *model);
  report()["generate_model"] = per_call(20, [&](int) { info = generate_model(s.brick, T, ModelConfig{}, *model); });

  auto scene_ptr = std::make_shared<Cloud>(scene);
  IcpRegistration icp;
  icp.set_model(model, &info);
  icp.align(scene_ptr, T);
  report()["icp_align_fused"] = per_call(20, [&](int) { icp.align(scene_ptr, T); });
  IcpConfig pcl_loop;
  pcl_loop.fused = false;  // PCL's IterativeClosestPoint itself
  IcpRegistration pcl_icp(pcl_loop);
  pcl_icp.set_model(model, &info);
  pcl_icp.align(scene_ptr, T);
  const Counts by_pcl = count(20, [&](int) { pcl_icp.align(scene_ptr, T); });
  report()["icp_align_pcl"] = by_pcl.total();
  EXPECT_GT(by_pcl.pcl, 0.0);  // the tags see PCL: if this fails, the attribution broke
  EXPECT_EQ(by_pcl.own, 0.0);
  refine_pose(scene, outline, s.brick, s.camera, T, RefineConfig{});
  report()["refine_pose"] = per_call(20, [&](int) { refine_pose(scene, outline, s.brick, s.camera, T, RefineConfig{}); });
  for (const char* stage : {"back_project", "outline", "generate_model", "refine_pose"}) {
    EXPECT_EQ(report()[stage], 0.0) << stage;
  }
}
