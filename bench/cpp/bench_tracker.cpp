// A whole Tracker::update per mode, cycling over noisy frames of a static brick.
#include <benchmark/benchmark.h>

#include "brickfit/tracker.hpp"
#include "frames.hpp"

using namespace brickfit;

static void BM_TrackerUpdate(benchmark::State& state) {
  const auto& s = bench::scene();
  TrackerConfig config;
  config.mode = static_cast<TrackerMode>(state.range(0));
  Tracker tracker(s.camera, Brick::mbzirc("red"), config);
  size_t k = 0;
  int invalid = 0;
  for (auto _ : state) {
    const auto& f = s.frames[k++ % s.frames.size()];
    const Estimate e = tracker.update(f.rgb, f.depth, &s.T_world_camera);
    invalid += !e.valid;
    benchmark::DoNotOptimize(e);
  }
  state.counters["invalid"] = invalid;
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(mode_name(config.mode));
}
BENCHMARK(BM_TrackerUpdate)
    ->Arg(static_cast<int>(TrackerMode::single))
    ->Arg(static_cast<int>(TrackerMode::init))
    ->Arg(static_cast<int>(TrackerMode::kf))
    ->Unit(benchmark::kMicrosecond);
