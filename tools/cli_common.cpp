#include "tools/cli_common.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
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

namespace {
std::string g_plugin_error;  // set by the registration callback a plugin calls
void add_from_plugin(const ControllerInfo& info) {
  if (g_plugin_error.empty()) g_plugin_error = register_controller(info);
}
}  // namespace

void load_plugins(const std::vector<std::string>& files) {
  static std::vector<std::string> loaded;
  for (const std::string& f : files) {
    if (std::find(loaded.begin(), loaded.end(), f) != loaded.end()) continue;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec))
      throw InputError("--plugin " + f + ": no such file (a shared library is expected)");
    // a relative name would be searched on the library path: load exactly the file given
    const std::string path = std::filesystem::absolute(f).string();
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) throw InputError("--plugin " + f + ": cannot load: " + ::dlerror());
    auto* entry = reinterpret_cast<void (*)(PluginAddFn)>(::dlsym(h, kPluginEntry));
    if (!entry)
      throw InputError("--plugin " + f + ": exports no " + kPluginEntry +
                       "(); see tools/examples/cpp/ for a plugin");
    g_plugin_error.clear();
    entry(&add_from_plugin);
    if (!g_plugin_error.empty()) throw InputError("--plugin " + f + ": " + g_plugin_error);
    loaded.push_back(f);  // kept loaded for the life of the process
  }
}

void SceneFlags::add_to(CLI::App& app) {
  app.add_option("--threads", threads,
                 "worker threads for each run's ticks (default: every core for run, cores / --jobs "
                 "for check and sweep); the results do not depend on it");
  app.add_option("--plugin", plugins,
                 "load controllers from this shared library first (repeatable)");
  app.add_option("--dt", dt_s, "tick length in seconds (scene default; valid (0, 1])");
  app.add_option("--duration", duration_s, "simulated seconds (scene default)");
  app.add_option("--model", model, "kinematic model: paper | pointmass (scene default: paper)");
  app.add_option("--avoidance", avoidance, "teammate avoidance: priority | mutual | none");
  app.add_option("--controller", controller,
                 "who decides: a built-in controller (`uavsim controllers`; scene default: apf)");
  app.add_option("--seed", seed, "random seed recorded with the run (sweeps derive from it)");
}

SceneOverrides SceneFlags::overrides() const {
  if (threads < 0 || threads > 1024)
    throw InputError("--threads: must lie in [1, 1024] (0: the default), got " + std::to_string(threads));
  load_plugins(plugins);  // before any scene names a controller they provide
  SceneOverrides o;
  o.dt_s = dt_s;
  o.duration_s = duration_s;
  o.model = model;
  o.avoidance = avoidance;
  o.controller = controller;
  o.seed = seed;
  return o;
}

}  // namespace uavsim::cli
