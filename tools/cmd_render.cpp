// tools/cmd_render.cpp: `uavsim render`: run a scene (or take an earlier run) and render frames.
//
// Frames are always drawn from the recorded trajectory.csv, so `render SCENE` and
// `render --replay DIR` of the same run give the same frames byte for byte.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include "sim/interrupt.h"

#include "tools/commands.h"
#ifdef UAVSIM_WITH_RENDER
#include "sim/render/render.h"
#endif

namespace uavsim::cli {

#ifndef UAVSIM_WITH_RENDER
void add_render_command(CLI::App& app, int&) {
  auto* cmd = app.add_subcommand("render", "render PNG frames (not in this build)");
  cmd->allow_extras();
  cmd->callback([] {
    throw InputError("render: this uavsim was built without the renderer (-DUAVSIM_RENDER=OFF)");
  });
}
#else
namespace {

// the command line of `uavsim render`, shared by its options and its callback
struct RenderArgs {
  std::string scene_path, replay, out;
  SceneFlags flags;
  render::RenderOptions o;
  double from = 0, to = 0;
  CLI::Option* from_opt = nullptr;  // given or not: the defaults are the run's start and end
  CLI::Option* to_opt = nullptr;
  ProgressFlags progress;
};

// declares the render's arguments and flags, bound to *a
void add_render_options(CLI::App& cmd, RenderArgs& a) {
  render::RenderOptions& o = a.o;
  auto* scene_opt = cmd.add_option("scene", a.scene_path, "scene file (JSON) to simulate first");
  auto* replay_opt =
      cmd.add_option("--replay", a.replay,
                     "render an existing run directory instead (default: none; simulate the "
                     "scene)");
  scene_opt->excludes(replay_opt);
  cmd.add_option("--out", a.out,
                 "with a scene: the run directory, frames in DIR/frames (required); with "
                 "--replay RUN: the folder the frames go to (default: RUN/frames)");
  cmd.add_flag("--force", o.force,
               "write into a non-empty folder that holds no uavsim run (with a scene), or "
               "replace frames another run left in --out (with --replay) (default: refuse)");
  cmd.add_option("--width", o.width, "frame width in pixels (16..8192)")->capture_default_str();
  cmd.add_option("--height", o.height, "frame height in pixels (16..8192)")
      ->capture_default_str();
  cmd.add_option("--fps", o.fps, "frames per simulated second, in (0, 1000]")
      ->capture_default_str();
  cmd.add_option("--camera", o.camera, "overview | chase | top | orbit")->capture_default_str();
  a.from_opt = cmd.add_option("--from", a.from, "first frame time, s (default: the run's start)");
  a.to_opt = cmd.add_option("--to", a.to, "last frame time, s (default: the run's end)");
  cmd.add_option("--trail", o.trail_s, "trail length, s")->capture_default_str();
  cmd.add_flag("--spheres", o.spheres,
               "draw each UAV's collision sphere (default: off)");
  cmd.add_option("--encoders", o.encoder_threads, "PNG encoder threads (0..64)")
      ->capture_default_str();
  a.progress.add_to(cmd);
  a.flags.add_to(cmd);
}

// a scene or --replay (one of them), --out with a scene, and every render flag: checked
// before anything is simulated or written; --from/--to and the stop flag go into a.o
void check_render_args(RenderArgs& a) {
  if (a.scene_path.empty() == a.replay.empty())
    throw InputError("render: give a scene file or --replay DIR (one of them)");
  if (!a.scene_path.empty() && a.out.empty())
    throw InputError("--out: required when rendering a scene (the run directory to write)");
  if (a.from_opt->count()) a.o.from_s = a.from;
  if (a.to_opt->count()) a.o.to_s = a.to;
  a.o.stop = &interrupted();
  render::validate_options(a.o);
}

// simulates the scene into --out, with the run's summary; the exit code when the run did not
// complete (then nothing is rendered), nullopt when it did
std::optional<int> simulate_scene(const RenderArgs& a, const SceneOverrides& ov) {
  check_output_dir("--out", a.out);
  std::optional<Scene> scene;
  {
    const AbortablePhase loading;
    scene.emplace(load_scene(a.scene_path, ov));
  }
  warn_unused_seed(a.flags, *scene, false, "render");
  // the run will span [0, duration]: a frame range outside it is refused now, not after
  // the simulation
  (void)render::frame_times(0.0, static_cast<double>(scene->ticks()) * scene->dt_s, a.o);
  RunWriter::Options wo;
  wo.force = a.o.force;
  const RunDirResult r = run_scene_to_dir(*scene, a.out, a.progress.show(), wo, a.flags.threads);
  print_summary(*scene, r.metrics, a.out);
  print_removed(r.removed);
  if (!r.metrics.completed) return r.metrics.numerical_faults ? 1 : 130;
  return std::nullopt;
}

// --replay: --seed has no effect (a warning); --out, when given, is where the frames go
void prepare_replay(RenderArgs& a) {
  if (a.flags.seed()) std::fprintf(stderr, "uavsim: warning: --seed has no effect on --replay\n");
  if (!a.out.empty()) {
    a.o.out_dir = a.out;
    check_output_dir("--out", a.out);
  }
}

// draws the frames of run_dir with a progress bar (frames per second), then says how many and
// where
render::RenderStats render_frames(const RenderArgs& a, const std::string& run_dir) {
  Progress bar("render", a.progress.show());
  const auto t0 = std::chrono::steady_clock::now();
  const render::RenderStats st =
      render::render_run(run_dir, a.o, [&](std::size_t done, std::size_t total) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        char extra[96];
        std::snprintf(extra, sizeof extra, "frame %zu/%zu, %.1f frames/s", done, total,
                      s > 0 ? static_cast<double>(done) / s : 0.0);
        bar.update(static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), extra);
      });
  bar.finish();
  std::printf("frames     %zu of %zu (%dx%d, %g fps, camera %s) in %.2f s: %.1f frames/s\n",
              st.frames, st.frames_total, a.o.width, a.o.height, a.o.fps, a.o.camera.c_str(),
              st.wall_s, st.fps);
  std::printf("frames in  %s/frame_%%05d.png\n", render::frames_dir(run_dir, a.o).string().c_str());
  return st;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("render", "simulate a scene (or --replay a run) and render PNG frames");
  auto a = std::make_shared<RenderArgs>();
  add_render_options(*cmd, *a);
  cmd->callback([a, &exit_code] {
    check_render_args(*a);
    const SceneOverrides ov = a->flags.overrides();
    std::string run_dir = a->replay;
    if (!a->scene_path.empty()) {
      if (const std::optional<int> rc = simulate_scene(*a, ov)) {
        exit_code = *rc;
        return;
      }
      run_dir = a->out;
    } else {
      prepare_replay(*a);
    }
    const render::RenderStats st = render_frames(*a, run_dir);
    if (st.interrupted) {
      std::printf("interrupted: %zu complete frames kept\n", st.frames);
      exit_code = 130;
    }
  });
}
#endif

}  // namespace uavsim::cli
