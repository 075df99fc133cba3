#include "tools/cli_common.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace uavsim::cli {

std::atomic<bool>& interrupted() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
extern "C" void on_signal(int) { interrupted().store(true); }
}  // namespace

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), tty_(::isatty(2) != 0), quiet_(quiet) {}

void Progress::update(std::int64_t done, std::int64_t total, const std::string& extra) {
  if (quiet_ || total <= 0) return;
  const double f = static_cast<double>(done) / static_cast<double>(total);
  if (tty_) {
    constexpr int kWidth = 30;
    const int fill = static_cast<int>(f * kWidth);
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %s", label_.c_str(), fill,
                 "##############################", kWidth - fill, "", static_cast<int>(f * 100),
                 extra.c_str());
    std::fflush(stderr);
    drawn_ = true;
    return;
  }
  const int decile = static_cast<int>(f * 10);
  if (decile != last_decile_) {
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d%% %s\n", label_.c_str(), decile * 10, extra.c_str());
  }
}

void Progress::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

void SceneFlags::add_to(CLI::App& app) {
  app.add_option("--dt", dt_s, "tick length in seconds (scene default; valid (0, 1])");
  app.add_option("--duration", duration_s, "simulated seconds (scene default)");
  app.add_option("--model", model, "kinematic model: paper | pointmass (scene default: paper)");
  app.add_option("--avoidance", avoidance, "teammate avoidance: priority | mutual | none");
  app.add_option("--seed", seed, "random seed recorded with the run (sweeps derive from it)");
}

SceneOverrides SceneFlags::overrides() const {
  SceneOverrides o;
  o.dt_s = dt_s;
  o.duration_s = duration_s;
  o.model = model;
  o.avoidance = avoidance;
  o.seed = seed;
  return o;
}

}  // namespace uavsim::cli
