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
void add_render_command(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("render", "simulate a scene (or --replay a run) and render PNG frames");
  auto scene_path = std::make_shared<std::string>();
  auto replay = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto flags = std::make_shared<SceneFlags>();
  auto o = std::make_shared<render::RenderOptions>();
  auto from = std::make_shared<double>(), to = std::make_shared<double>();
  auto progress = std::make_shared<ProgressFlags>();
  auto* scene_opt = cmd->add_option("scene", *scene_path, "scene file (JSON) to simulate first");
  auto* replay_opt =
      cmd->add_option("--replay", *replay,
                      "render an existing run directory instead (default: none; simulate the "
                      "scene)");
  scene_opt->excludes(replay_opt);
  cmd->add_option("--out", *out,
                  "with a scene: the run directory, frames in DIR/frames (required); with "
                  "--replay RUN: the folder the frames go to (default: RUN/frames)");
  cmd->add_flag("--force", o->force,
                "write into a non-empty folder that holds no uavsim run (with a scene), or "
                "replace frames another run left in --out (with --replay) (default: refuse)");
  cmd->add_option("--width", o->width, "frame width in pixels (16..8192)")->capture_default_str();
  cmd->add_option("--height", o->height, "frame height in pixels (16..8192)")
      ->capture_default_str();
  cmd->add_option("--fps", o->fps, "frames per simulated second, in (0, 1000]")
      ->capture_default_str();
  cmd->add_option("--camera", o->camera, "overview | chase | top | orbit")->capture_default_str();
  auto* from_opt =
      cmd->add_option("--from", *from, "first frame time, s (default: the run's start)");
  auto* to_opt = cmd->add_option("--to", *to, "last frame time, s (default: the run's end)");
  cmd->add_option("--trail", o->trail_s, "trail length, s")->capture_default_str();
  cmd->add_flag("--spheres", o->spheres,
                "draw each UAV's collision sphere (default: off)");
  cmd->add_option("--encoders", o->encoder_threads, "PNG encoder threads (0..64)")
      ->capture_default_str();
  progress->add_to(*cmd);
  flags->add_to(*cmd);
  cmd->callback([=, &exit_code] {
    if (scene_path->empty() == replay->empty())
      throw InputError("render: give a scene file or --replay DIR (one of them)");
    if (!scene_path->empty() && out->empty())
      throw InputError("--out: required when rendering a scene (the run directory to write)");
    if (from_opt->count()) o->from_s = *from;
    if (to_opt->count()) o->to_s = *to;
    o->stop = &interrupted();
    // every flag is checked before anything is simulated or written
    render::validate_options(*o);
    const SceneOverrides ov = flags->overrides();
    std::string run_dir = *replay;
    if (!scene_path->empty()) {
      check_output_dir("--out", *out);
      std::optional<Scene> scene;
      {
        const AbortablePhase loading;
        scene.emplace(load_scene(*scene_path, ov));
      }
      warn_unused_seed(*flags, *scene, false, "render");
      // the run will span [0, duration]: a frame range outside it is refused now, not after
      // the simulation
      (void)render::frame_times(0.0, static_cast<double>(scene->ticks()) * scene->dt_s, *o);
      RunWriter::Options wo;
      wo.force = o->force;
      const RunDirResult r = run_scene_to_dir(*scene, *out, progress->show(), wo, flags->threads);
      print_summary(*scene, r.metrics, *out);
      print_removed(r.removed);
      if (!r.metrics.completed) {
        exit_code = r.metrics.numerical_faults ? 1 : 130;
        return;
      }
      run_dir = *out;
    } else {
      if (flags->seed()) std::fprintf(stderr, "uavsim: warning: --seed has no effect on --replay\n");
      if (!out->empty()) {
        o->out_dir = *out;
        check_output_dir("--out", *out);
      }
    }
    Progress bar("render", progress->show());
    const auto t0 = std::chrono::steady_clock::now();
    const render::RenderStats st =
        render::render_run(run_dir, *o, [&](std::size_t done, std::size_t total) {
          const double s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          char extra[96];
          std::snprintf(extra, sizeof extra, "frame %zu/%zu, %.1f frames/s", done, total,
                        s > 0 ? static_cast<double>(done) / s : 0.0);
          bar.update(static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), extra);
        });
    bar.finish();
    std::printf("frames     %zu of %zu (%dx%d, %g fps, camera %s) in %.2f s: %.1f frames/s\n",
                st.frames, st.frames_total, o->width, o->height, o->fps, o->camera.c_str(),
                st.wall_s, st.fps);
    std::printf("frames in  %s/frame_%%05d.png\n",
                render::frames_dir(run_dir, *o).string().c_str());
    if (st.interrupted) {
      std::printf("interrupted: %zu complete frames kept\n", st.frames);
      exit_code = 130;
    }
  });
}
#endif

}  // namespace uavsim::cli
