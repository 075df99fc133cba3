// tools/commands.h: the uavsim subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "sim/metrics.h"
#include "sim/scene.h"
#include "tools/cli_common.h"

namespace uavsim::cli {

// each registers a subcommand; its callback sets exit_code (0 ok, 1 failed, 2 bad input, 130
// interrupted)
void add_run_command(CLI::App& app, int& exit_code);
void add_render_command(CLI::App& app, int& exit_code);  // tools/cmd_render.cpp
void add_check_command(CLI::App& app, int& exit_code);   // tools/cmd_check.cpp
void add_sweep_command(CLI::App& app, int& exit_code);   // tools/cmd_sweep.cpp
void add_controllers_command(CLI::App& app, int& exit_code);  // tools/cmd_run.cpp

// shared by run and render
Metrics run_scene_to_dir(const Scene& scene, const std::string& out_dir, bool quiet);
void print_summary(const Scene& scene, const Metrics& m, const std::string& out_dir);

}  // namespace uavsim::cli
