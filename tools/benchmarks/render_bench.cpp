// tools/bench/render_bench.cpp: frames per second of the renderer (sim/render).
//   render-only:   FrameRenderer::render into an RGBA image
//   encode-only:   one frame's RGBA -> PNG bytes (lodepng + zlib)
//   end-to-end:    render_run on a synthetic run directory (draw + encoder pool + atomic writes)
// each reports "frames/s" as a rate counter. args: width, height.
// run: build/uavsim_bench --benchmark_filter='BM_(Render|Encode|EndToEnd)'
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "sim/render/frame_renderer.h"
#include "sim/render/render.h"
#include "tests/sim/fixture_run.h"

namespace {

namespace fs = std::filesystem;
using namespace uavsim;
using namespace uavsim::render;

// a 5-UAV, 60 s synthetic run, written once per process
const fs::path& bench_run_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "uavsim_render_bench_run";
    fs::remove_all(d);
    uavsim::testing::FixtureOptions o;
    o.duration_s = 60;
    uavsim::testing::write_fixture_run(d, o);
    return d;
  }();
  return dir;
}

const RunData& bench_run() {
  static const RunData run = load_run(bench_run_dir());
  return run;
}

RenderOptions opts_for(const benchmark::State& state) {
  RenderOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  return o;
}

void BM_RenderOnly(benchmark::State& state) {
  FrameRenderer r(bench_run(), opts_for(state));
  Image img;
  double t = 0;
  for (auto _ : state) {
    r.render(t, img);
    benchmark::DoNotOptimize(img.rgba.data());
    t = t + 0.1 > 60 ? 0 : t + 0.1;
  }
  state.counters["frames/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_EncodeOnly(benchmark::State& state) {
  FrameRenderer r(bench_run(), opts_for(state));
  Image img;
  r.render(30, img);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto png = encode_png(img, 2);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["png_kB"] = double(bytes) / 1024;
}

void BM_EndToEnd(benchmark::State& state) {
  RenderOptions o = opts_for(state);
  o.fps = 1;  // 61 frames over the 60 s run
  o.out_dir = bench_run_dir() / ("frames_" + std::to_string(o.width));
  std::size_t frames = 0;
  for (auto _ : state) frames += render_run(bench_run(), o).frames;
  state.counters["frames/s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_RenderOnly)
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_EncodeOnly)
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_EndToEnd)
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// no BENCHMARK_MAIN(): the binary links benchmark::benchmark_main (tools/CMakeLists.txt)
