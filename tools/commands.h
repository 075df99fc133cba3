// tools/commands.h: the uavsim subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "sim/metrics.h"
#include "sim/run_format.h"
#include "sim/runner.h"
#include "sim/scene.h"
#include "tools/cli_common.h"

namespace uavsim::cli {

// each registers a subcommand; its callback sets exit_code (0 ok, 1 failed, 2 bad input, 130
// interrupted)
void add_plot_command(CLI::App& app, int& exit_code);  // tools/cmd_plot.cpp
void add_run_command(CLI::App& app, int& exit_code);
void add_render_command(CLI::App& app, int& exit_code);  // tools/cmd_render.cpp
void add_check_command(CLI::App& app, int& exit_code);   // tools/cmd_check.cpp
void add_sweep_command(CLI::App& app, int& exit_code);   // tools/cmd_sweep.cpp
void add_study_command(CLI::App& app, int& exit_code);   // tools/cmd_study.cpp
void add_controllers_command(CLI::App& app, int& exit_code);  // tools/cmd_run.cpp
void add_view_command(CLI::App& app, int& exit_code);          // tools/cmd_view.cpp

// the replay page of a run directory (tools/cmd_view.cpp): writes `out` (default RUN/view.html)
struct ViewOptions;
void add_view_options(CLI::App& cmd, ViewOptions& o);
std::filesystem::path write_view(const std::filesystem::path& run_dir, const ViewOptions& opts,
                                 const std::filesystem::path& out, bool quiet);
// (check_output_file and check_output_dir, the checks before any work, are in tools/cli_common.h)
// creates DIR for a command's output files, refusing (InputError naming the flag) a file or an
// unwritable place, before any run starts (tools/out_dir.cpp; sweep, study). True when it
// created DIR.
bool prepare_out_dir(const std::string& flag, const std::filesystem::path& dir);

// shared by run and render: the run, with progress on stderr when show_progress
RunDirResult run_scene_to_dir(const Scene& scene, const std::string& out_dir, bool show_progress,
                              const RunWriter::Options& writer = {}, int threads = 0,
                              bool time_stages = false);
// "stages     ms a tick: targets 0.02, plan 3.31 (prepare 0.19, ...), ...; 3.78 in all"
std::string stage_times_text(const StageTimer& t);
// "removed    the earlier run's plots/, frames/ (...)" when a run replaced one that had them
void print_removed(const std::vector<std::string>& removed);
// a warning on stderr when --seed was given but cannot change what `command` does with `scene`
// (the simulation is deterministic; the seed feeds sweeps and variants only)
void warn_unused_seed(const SceneFlags& flags, const Scene& scene, bool variant,
                      const char* command);
// --trajectory and --record-every as writer options (InputError naming the flag)
RunWriter::Options writer_options(const std::string& trajectory, int record_every);
void print_summary(const Scene& scene, const Metrics& m, const std::string& out_dir);

}  // namespace uavsim::cli
