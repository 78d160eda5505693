// One benchmark per stage of the pipeline, on the frames of frames.hpp.
#include <benchmark/benchmark.h>

#include "brickfit/icp.hpp"
#include "brickfit/initialization.hpp"
#include "brickfit/kalman.hpp"
#include "brickfit/model.hpp"
#include "brickfit/pose.hpp"
#include "brickfit/refine.hpp"
#include "brickfit/segmentation.hpp"
#include "frames.hpp"

using namespace brickfit;

namespace {
const Brick kBrick = Brick::mbzirc("red");
constexpr int kErosion = 2;

// The brick's bounding box grown as the tracker's predicted region is (30 % + 12 px).
cv::Rect tracked_roi(const bench::Scene& s) {
  Segmenter seg;
  const cv::Rect b = seg.segment(s.frames[0].rgb, kBrick.hsv, {}, 50).bbox;
  const int mx = static_cast<int>(0.3 * b.width) + 12, my = static_cast<int>(0.3 * b.height) + 12;
  return cv::Rect(b.x - mx, b.y - my, b.width + 2 * mx, b.height + 2 * my) &
         cv::Rect(0, 0, s.camera.width, s.camera.height);
}

Cloud::Ptr scene_points(const bench::Scene& s, int max_points, size_t frame = 0) {
  Segmenter seg;
  seg.segment(s.frames[frame].rgb, kBrick.hsv, {}, 50, kErosion);
  auto cloud = std::make_shared<Cloud>();
  seg.back_project(s.frames[frame].depth, s.camera, max_points, 0.2f, 10.0f, *cloud);
  return cloud;
}
}  // namespace

// Arguments: image width, the tracked region (1) or the whole frame (0), the sampling budget
// (0: every pixel; 4096: the tracker's default, TrackerConfig.segmentation_budget).
static void BM_Segmentation(benchmark::State& state) {
  const auto& s = bench::scene(static_cast<int>(state.range(0)));
  const cv::Rect roi = state.range(1) ? tracked_roi(s) : cv::Rect();
  Segmenter seg;
  seg.set_budget(static_cast<int>(state.range(2)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(seg.segment(s.frames[0].rgb, kBrick.hsv, roi, 50, kErosion));
  }
  state.counters["pixels"] = roi.empty() ? s.camera.width * s.camera.height : roi.area();
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(state.range(1) ? "tracked region" : "full frame") +
                 (state.range(2) ? ", sampled on a budget" : ", every pixel"));
}
BENCHMARK(BM_Segmentation)
    ->Args({640, 0, 0})->Args({320, 0, 0})->Args({640, 1, 0})->Args({640, 0, 4096})->Args({640, 1, 4096})
    ->Unit(benchmark::kMicrosecond);

static void BM_BackProjection(benchmark::State& state) {
  const auto& s = bench::scene();
  Segmenter seg;
  seg.segment(s.frames[0].rgb, kBrick.hsv, {}, 50, kErosion);
  Cloud cloud;
  for (auto _ : state) {
    benchmark::DoNotOptimize(seg.back_project(s.frames[0].depth, s.camera, static_cast<int>(state.range(0)),
                                              0.2f, 10.0f, cloud));
  }
  state.counters["points"] = static_cast<double>(cloud.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BackProjection)->Arg(500)->Arg(0)->Unit(benchmark::kMicrosecond);

static void BM_ModelGeneration(benchmark::State& state) {
  const auto& s = bench::scene();
  const Eigen::Isometry3d T = s.frames[0].T_camera_brick;
  Cloud model;
  for (auto _ : state) benchmark::DoNotOptimize(generate_model(kBrick, T, ModelConfig{}, model));
  state.counters["points"] = static_cast<double>(model.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelGeneration)->Unit(benchmark::kMicrosecond);

// ICP from a cold guess (the initialisation module's pose) or a warm one (the pose fitted on
// another frame), 500 scene points; correspondences from the model's face grids (the
// tracker's default) or from PCL's kd-tree (built inside, once per call).
static void BM_Icp(benchmark::State& state) {
  const auto& s = bench::scene();
  const bool warm = state.range(0) != 0;
  IcpConfig config;
  config.use_face_grids = state.range(1) != 0;
  config.fused = state.range(2) != 0;
  const auto cloud = scene_points(s, 500, 1);
  const Eigen::Matrix3d R_wc = s.T_world_camera.linear();
  Eigen::Isometry3d guess = initial_pose(*cloud, R_wc, initial_yaw(*cloud, R_wc), kBrick);
  IcpRegistration icp(config);
  auto model = std::make_shared<Cloud>();
  if (warm) {
    IcpRegistration warm_up;  // default config, as the tracker's previous frame
    const ModelInfo info0 = generate_model(kBrick, guess, ModelConfig{}, *model);
    warm_up.set_model(model, &info0);
    guess = warm_up.align(scene_points(s, 500, 0), guess).T_camera_brick;
  }
  const ModelInfo info = generate_model(kBrick, guess, ModelConfig{}, *model);
  int iterations = 0;
  for (auto _ : state) {
    icp.set_model(model, &info);
    const IcpResult r = icp.align(cloud, guess);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["icp_iterations"] = iterations;
  state.counters["model_points"] = static_cast<double>(model->size());
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(warm ? "warm (tracked) guess" : "cold (initialisation) guess") +
                 (config.use_face_grids ? ", face grids" : ", PCL kd-tree") +
                 (config.use_face_grids && config.fused ? ", fused loop" : ", PCL's loop"));
}
// Arguments: warm guess, face grids, fused loop (brickfit's loop of PCL's ICP; with grids only).
BENCHMARK(BM_Icp)
    ->Args({0, 1, 1})->Args({1, 1, 1})->Args({0, 1, 0})->Args({1, 1, 0})->Args({0, 0, 0})->Args({1, 0, 0})
    ->Unit(benchmark::kMicrosecond);

// The refinement (refine.hpp) from ICP's tracked result, with and without the outline.
static void BM_Refine(benchmark::State& state) {
  const auto& s = bench::scene();
  RefineConfig config;
  config.use_silhouette = state.range(0) != 0;
  Segmenter seg;
  seg.segment(s.frames[1].rgb, kBrick.hsv, {}, 50, kErosion);
  Cloud cloud;
  seg.back_project(s.frames[1].depth, s.camera, 500, 0.2f, 10.0f, cloud);
  std::vector<Eigen::Vector2f> outline;
  seg.outline(outline);
  const Eigen::Isometry3d guess = s.frames[1].T_camera_brick * Eigen::Translation3d(0.005, -0.002, 0.002);
  int iterations = 0;
  for (auto _ : state) {
    const RefineResult r = refine_pose(cloud, outline, kBrick, s.camera, guess, config);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = iterations;
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["outline_pixels"] = static_cast<double>(std::min<size_t>(outline.size(), config.max_edge_points));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(config.use_silhouette ? "box + silhouette, 5 mm off" : "box alone, 5 mm off");
}
BENCHMARK(BM_Refine)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

static void BM_KalmanPredictUpdate(benchmark::State& state) {
  KalmanFilter kf;
  Pose6 z;
  z << 0.0, 0.3, 1.0, 0.6, 0.4, 0.0;
  kf.reset(z);
  double t = 0.0;
  for (auto _ : state) {
    kf.predict(1.0 / 30.0);
    t += 1.0 / 30.0;
    z[2] = 1.0 - 0.01 * std::sin(t);
    benchmark::DoNotOptimize(kf.update(z));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_KalmanPredictUpdate)->Unit(benchmark::kNanosecond);
