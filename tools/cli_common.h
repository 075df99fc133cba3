// tools/cli_common.h: pieces shared by the uavsim subcommands: interrupt flag, progress bar,
// scene flags.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace uavsim::cli {

// set by SIGINT / SIGTERM; long loops poll it and stop cleanly
std::atomic<bool>& interrupted();
void install_signal_handlers();

// a progress bar on stderr when it is a terminal, else a line every 10 %
class Progress {
 public:
  explicit Progress(std::string label, bool quiet = false);
  void update(std::int64_t done, std::int64_t total, const std::string& extra = "");
  void finish();

 private:
  std::string label_;
  bool tty_, quiet_;
  int last_decile_ = -1;
  bool drawn_ = false;
};

// loads controller plugins (--plugin FILE): InputError naming the file when one cannot be loaded
void load_plugins(const std::vector<std::string>& files);

// the flags every scene-running command takes
struct SceneFlags {
  std::optional<double> dt_s, duration_s;
  std::optional<std::string> model, avoidance, controller;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> plugins;
  int threads = 0;  // --threads: the tick's worker threads (0: the command's default)
  void add_to(CLI::App& app);
  SceneOverrides overrides() const;
};

}  // namespace uavsim::cli
