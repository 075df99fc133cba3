// tools/cli_common.h: pieces shared by the uavsim subcommands: signals, progress, output checks,
// scene flags.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace uavsim::cli {

// Set by the first SIGINT / SIGTERM; loops that poll it (ticks, frames, sweep and check runs)
// stop cleanly and the command exits with 130. A signal that arrives while no loop polls and
// nothing is being written (an AbortablePhase, sim/interrupt.h: loading, parsing, packing) ends
// the process at once with 130, as does a second signal (its temporaries are removed by the
// next run into the same place).
std::atomic<bool>& interrupted();
void install_signal_handlers();

// Progress on stderr: shown when stderr is a terminal (a bar redrawn in place) or with
// --progress (a line at a time), never with -q. Rate-limited (10 redraws a second on a terminal,
// a line every 2 s otherwise) and with an ETA from the rate so far.
class Progress {
 public:
  Progress(std::string label, bool enabled);
  // `extra` follows the percentage (e.g. "t=84.0 s" or "frame 120/2001, 85 frames/s")
  void update(std::int64_t done, std::int64_t total, const std::string& extra = "");
  void finish();
  bool enabled() const { return enabled_; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool enabled_, tty_;
  Clock::time_point start_, last_;
  bool drawn_ = false, shown_ = false;
};

// the progress flags of a command: -q,--quiet and --progress
struct ProgressFlags {
  bool quiet = false, progress = false;
  void add_to(CLI::App& app);
  bool show() const;  // !quiet && (progress || stderr is a terminal)
};

// loads controller plugins (--plugin FILE): InputError naming the file when one cannot be loaded
void load_plugins(const std::vector<std::string>& files);

// A file the command will write, checked before any work starts: InputError naming the flag and
// the path the user gave when it is a directory, or its folder is missing, not a directory or
// not writable (read-only file system, permissions).
void check_output_file(const std::string& flag, const std::filesystem::path& file);
// A directory the command will write into (created if missing), checked before any work starts:
// InputError naming the flag and the path when it is a file, or the nearest folder that exists
// on its path is not a writable directory. Creates nothing.
void check_output_dir(const std::string& flag, const std::filesystem::path& dir);

// --seed N: a whole number in [0, 2^63 - 1], as in a scene file; InputError naming the flag
std::uint64_t parse_seed(const std::string& flag, const std::string& text);

// the flags every scene-running command takes
struct SceneFlags {
  std::optional<double> dt_s, duration_s;
  std::optional<std::string> model, avoidance, controller;
  std::optional<std::string> seed_text;  // --seed, checked by overrides()
  std::vector<std::string> plugins;
  int threads = 0;  // --threads: the tick's worker threads (0: the command's default)
  void add_to(CLI::App& app);
  SceneOverrides overrides() const;
  std::optional<std::uint64_t> seed() const;  // --seed, checked
};

}  // namespace uavsim::cli
