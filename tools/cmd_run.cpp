// tools/cmd_run.cpp: `uavsim run SCENE --out DIR`: one headless simulation with its outputs.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

#include "sim/interrupt.h"
#include "sim/runner.h"
#include "sim/sim.h"
#include "sim/sweep.h"
#include "tools/commands.h"
#include "tools/view_pack.h"

namespace uavsim::cli {

namespace {

// --variant SEED: any 64-bit seed (sweeps print them), as a whole number
std::uint64_t parse_variant(const std::string& text) {
  std::uint64_t v = 0;
  const char* e = text.data() + text.size();
  const auto r = std::from_chars(text.data(), e, v);
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
      r.ec != std::errc() || r.ptr != e)
    throw InputError("--variant: must be a variant seed printed by `uavsim sweep` (a whole "
                     "number in [0, 18446744073709551615]), got \"" + text + "\"");
  return v;
}


}  // namespace

void print_summary(const Scene& scene, const Metrics& m, const std::string& out_dir) {
  std::printf("%s\n", summary_text(scene, m).c_str());
  if (!out_dir.empty()) {
    std::string files;
    for (const char* f : {"trajectory.csv", "trajectory.h5", "metrics.json", "events.jsonl",
                          "run_scene.json"})
      if (std::filesystem::exists(std::filesystem::path(out_dir) / f))
        files += (files.empty() ? "" : ",") + std::string(f);
    std::printf("outputs    %s/{%s}\n", out_dir.c_str(), files.c_str());
  }
}

RunDirResult run_scene_to_dir(const Scene& scene, const std::string& out_dir, bool show_progress,
                              const RunWriter::Options& writer, int threads, bool time_stages) {
  Progress bar("run " + scene.name, show_progress);
  RunOptions o;
  o.threads = threads;
  o.time_stages = time_stages;
  o.stop = &interrupted();
  o.progress = [&](std::int64_t done, std::int64_t total) {
    char extra[64];
    std::snprintf(extra, sizeof extra, "t=%.1f s", static_cast<double>(done) * scene.dt_s);
    bar.update(done, total, extra);
  };
  RunDirResult r;
  try {
    r = run_to_dir(scene, out_dir, o, writer);
  } catch (...) {
    bar.finish();
    throw;
  }
  bar.finish();
  return r;
}

std::string stage_times_text(const StageTimer& t) {
  // milliseconds per run of a stage (the last tick runs only the first ones)
  auto ms = [&](Stage s) { return t.runs_of(s) > 0 ? 1e3 * t.seconds_of(s) / static_cast<double>(t.runs_of(s)) : 0.0; };
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  // the stages in tick order, by their names (stage_name: the one list); the plan's parts
  // ("plan.prepare", ...) after their sum, in parentheses
  std::string text = "stages     ms a tick: ", parts;
  double all = 0, plan = 0;
  auto end_plan = [&] {
    if (parts.empty()) return;
    text += "plan " + num(plan) + " (" + parts + "), ";
    parts.clear();
  };
  for (std::size_t k = 0; k < kStageCount; ++k) {
    const auto s = static_cast<Stage>(k);
    const std::string name = stage_name(s);
    const double v = ms(s);
    all += v;
    if (name.starts_with("plan.")) {
      plan += v;
      parts += (parts.empty() ? "" : ", ") + name.substr(5) + " " + num(v);
      continue;
    }
    end_plan();
    text += name + " " + num(v) + ", ";
  }
  end_plan();
  text.resize(text.size() - 2);  // the last ", "
  return text + "; " + num(all) + " in all";
}

void print_removed(const std::vector<std::string>& removed) {
  if (removed.empty()) return;
  std::string list;
  for (const std::string& r : removed) list += (list.empty() ? "" : ", ") + r;
  std::printf("removed    the earlier run's %s (made from the run this one replaced)\n",
              list.c_str());
}

void warn_unused_seed(const SceneFlags& flags, const Scene& scene, bool variant,
                      const char* command) {
  if (!flags.seed_text) return;
  if (variant) {
    std::fprintf(stderr,
                 "uavsim: warning: --seed has no effect with --variant: the variant's seed "
                 "decides its starts\n");
  } else if (!scene.sweep) {
    std::fprintf(stderr,
                 "uavsim: warning: --seed has no effect on %s of %s: the simulation is "
                 "deterministic and the scene has no sweep block (the seed is only recorded)\n",
                 command, scene.file.string().c_str());
  } else {
    std::fprintf(stderr,
                 "uavsim: warning: --seed has no effect on %s: it seeds `uavsim sweep`; to fly "
                 "one variant, give --variant SEED\n",
                 command);
  }
}

RunWriter::Options writer_options(const std::string& trajectory, int record_every) {
  RunWriter::Options o;
  if (!parse_trajectory_format(trajectory, &o.trajectory))
    throw InputError("--trajectory: must be csv, hdf5 or none, got \"" + trajectory + "\"");
  if (record_every < 1 || record_every > 1000000)
    throw InputError("--record-every: must be a whole number in [1, 1000000], got " +
                     std::to_string(record_every));
  o.record_every = record_every;
  return o;
}

void add_controllers_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("controllers", "list the built-in controllers, one a line");
  auto plugins = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--plugin", *plugins, "also list the controllers of this shared library");
  cmd->callback([&exit_code, plugins] {
    load_plugins(*plugins);
    std::size_t w = 0;
    for (const ControllerInfo& c : builtin_controllers()) w = std::max(w, std::strlen(c.name));
    for (const ControllerInfo& c : builtin_controllers())
      std::printf("%-*s  %s\n", static_cast<int>(w), c.name, c.description);
    exit_code = 0;
  });
}

void add_run_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("run", "simulate a scene headless and write its outputs");
  auto scene_path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto flags = std::make_shared<SceneFlags>();
  auto progress = std::make_shared<ProgressFlags>();
  auto force = std::make_shared<bool>(false);
  auto variant = std::make_shared<std::optional<std::string>>();
  auto view = std::make_shared<bool>(false);
  auto traj = std::make_shared<std::string>("csv");
  auto every = std::make_shared<int>(1);
  auto view_opts = std::make_shared<ViewOptions>();
  auto stage_times = std::make_shared<bool>(false);
  cmd->add_option("scene", *scene_path, "scene file (JSON)")->required();
  cmd->add_option("--variant", *variant,
                  "run the sweep variant with this seed (as printed by `uavsim sweep`) instead of "
                  "the scene itself (default: the scene itself)");
  cmd->add_option("--out", *out,
                  "output directory (created if missing); an earlier run there is replaced, with "
                  "what was made from it (frames/, plots/, video.*, view.html)")
      ->required();
  cmd->add_flag("--force", *force,
                "write into a non-empty directory that holds no uavsim run (default: refuse)");
  progress->add_to(*cmd);
  cmd->add_option("--trajectory", *traj,
                  "trajectory file: csv (trajectory.csv) | hdf5 (trajectory.h5) | none")
      ->capture_default_str();
  cmd->add_option("--record-every", *every,
                  "record every k-th tick (and the last); the hash still covers every tick")
      ->capture_default_str();
  cmd->add_flag("--view", *view,
                "also write DIR/view.html, the 3-D replay (uavsim view) (default: off)");
  cmd->add_flag("--stage-times", *stage_times,
                "also print the wall time a tick of each stage: targets, plan (in its four "
                "parts), measure, record, integrate, sync, detect (default: off)");
  add_view_options(*cmd, *view_opts);
  flags->add_to(*cmd);
  cmd->callback([=, &exit_code] {
    // every flag, and the place to write, before the scene is read
    if (*view) validate_view_options(*view_opts);
    RunWriter::Options writer = writer_options(*traj, *every);
    writer.force = *force;
    if (*view && writer.trajectory == TrajectoryFormat::kNone)
      throw InputError("--view: needs a trajectory file; drop --trajectory none");
    const bool has_variant = variant->has_value();
    const std::uint64_t variant_seed = has_variant ? parse_variant(**variant) : 0;
    const SceneOverrides ov = flags->overrides();
    check_output_dir("--out", *out);
    std::optional<Scene> loaded;
    {
      const AbortablePhase loading;  // nothing written yet: a signal may end the process here
      loaded.emplace(load_scene(*scene_path, ov));
    }
    Scene& scene = *loaded;
    warn_unused_seed(*flags, scene, has_variant, "run");
    if (has_variant) {
      // the same jitter the sweep applied (sim/sweep.h), then the scene's own checks
      scene = make_variant(scene, variant_seed);
      if (const std::string why = infeasibility(scene, *scene.sweep); !why.empty())
        std::fprintf(stderr, "uavsim: note: variant %llu is infeasible (a sweep skips it): %s\n",
                     static_cast<unsigned long long>(variant_seed), why.c_str());
      validate_scene(scene);
    }
    const RunDirResult r =
        run_scene_to_dir(scene, *out, progress->show(), writer, flags->threads, *stage_times);
    print_summary(scene, r.metrics, *out);
    if (*stage_times) std::printf("%s\n", stage_times_text(r.timer).c_str());
    print_removed(r.removed);
    if (*view)
      std::printf("view       %s\n", write_view(*out, *view_opts, {}, !progress->show()).c_str());
    exit_code = r.metrics.completed ? 0 : (r.metrics.numerical_faults ? 1 : 130);
  });
}

}  // namespace uavsim::cli
