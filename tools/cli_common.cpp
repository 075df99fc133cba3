#include "tools/cli_common.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "sim/input_file.h"
#include "sim/interrupt.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

namespace {
// namespace scope and constant-initialised: the handler must not run a static's initialiser
std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int) {
  // nothing half-written (or a second signal: the user insists): end now, exit 130
  if (in_abortable_phase() || g_interrupted.load()) {
    static const char msg[] = "\nuavsim: interrupted\n";
    const ssize_t n = ::write(2, msg, sizeof msg - 1);
    (void)n;
    ::_exit(130);
  }
  g_interrupted.store(true);
}

std::string lower_reason(int err) {
  std::string s = std::strerror(err);
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

// "4 s", "2 min 5 s", "1 h 3 min"
std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char b[48];
  if (t < 60)
    std::snprintf(b, sizeof b, "%ld s", t);
  else if (t < 3600)
    std::snprintf(b, sizeof b, "%ld min %ld s", t / 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld h %ld min", t / 3600, (t % 3600) / 60);
  return b;
}

}  // namespace

std::atomic<bool>& interrupted() { return g_interrupted; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

// ---- progress ----

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)),
      enabled_(enabled),
      tty_(::isatty(2) != 0),
      start_(Clock::now()),
      last_(start_) {}

void Progress::update(std::int64_t done, std::int64_t total, const std::string& extra) {
  if (!enabled_ || total <= 0) return;
  const auto now = Clock::now();
  const bool last = done >= total;
  // rate-limited; the first and the final state are always shown
  const auto gap = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(2000);
  if (shown_ && !last && now - last_ < gap) return;
  last_ = now;
  shown_ = true;
  const double f = std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string eta;
  if (last)
    eta = "done in " + duration_text(elapsed);
  else if (f > 0 && elapsed > 0.5)
    eta = "ETA " + duration_text(elapsed * (1 - f) / f);
  std::string tail = extra;
  if (!eta.empty()) tail += (tail.empty() ? "" : ", ") + eta;
  if (tty_) {
    constexpr int kWidth = 30;
    const int fill = static_cast<int>(f * kWidth);
    // \033[K clears what a longer earlier line left
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %s\033[K", label_.c_str(), fill,
                 "##############################", kWidth - fill, "", static_cast<int>(f * 100),
                 tail.c_str());
    drawn_ = true;
  } else {
    std::fprintf(stderr, "%s: %d%%%s%s\n", label_.c_str(), static_cast<int>(f * 100),
                 tail.empty() ? "" : " ", tail.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

void ProgressFlags::add_to(CLI::App& app) {
  app.add_flag("-q,--quiet", quiet, "no progress output (default: off)");
  app.add_flag("--progress", progress,
               "show progress even when stderr is not a terminal: a line every 2 s (default: "
               "only on a terminal)");
}

bool ProgressFlags::show() const { return !quiet && (progress || ::isatty(2) != 0); }

// ---- plugins ----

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
    // a regular file only: dlopen() of a FIFO would block
    if (const std::string why = input_file_problem(f); !why.empty())
      throw InputError("--plugin " + f + ": " +
                       (why == "no such file" ? why + " (a shared library is expected)" : why));
    // a relative name would be searched on the library path: load exactly the file given
    const std::string path = fs::absolute(f).string();
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) throw InputError("--plugin " + f + ": cannot load: " + ::dlerror());
    // the interface it was built against, before anything of it is called (planner/controller.h,
    // kPluginAbi); dlsym on the handle finds the plugin's own definition, not this program's
    auto* abi = reinterpret_cast<int (*)()>(::dlsym(h, kPluginAbiSymbol));
    const int version = abi ? abi() : 0;
    if (version != kPluginAbi) {
      ::dlclose(h);
      throw InputError("--plugin " + f + ": built for plugin interface " +
                       (abi ? std::to_string(version) : std::string("0 (before versions)")) +
                       ", this uavsim has " + std::to_string(kPluginAbi) +
                       ": rebuild it against this uavsim's headers (planner/controller.h)");
    }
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

// ---- outputs ----

namespace {

// the nearest folder on `p`'s path that exists (p itself when it does), and whether it is one
fs::path nearest_existing(const fs::path& p) {
  fs::path q = p;
  std::error_code ec;
  while (!q.empty() && !fs::exists(fs::symlink_status(q, ec)) && q.has_parent_path() &&
         q.parent_path() != q)
    q = q.parent_path();
  if (q.empty() || !fs::exists(fs::symlink_status(q, ec))) return ".";
  return q;
}

void require_writable_folder(const std::string& flag, const fs::path& given,
                             const fs::path& folder) {
  std::error_code ec;
  const fs::file_status st = fs::status(folder, ec);
  if (!fs::is_directory(st)) {
    const std::string what = ec ? lower_reason(ec.value()) : "is not a directory";
    throw InputError(flag + " " + given.string() + ": " +
                     (folder == given ? what : "folder " + folder.string() + " " + what));
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw InputError(flag + " " + given.string() + ": " +
                     (folder == given ? std::string("directory") : "folder " + folder.string()) +
                     " is not writable (" + lower_reason(errno) + ")");
}

}  // namespace

void check_output_file(const std::string& flag, const fs::path& file) {
  if (file.empty()) throw InputError(flag + ": needs a file name");
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw InputError(flag + " " + file.string() + ": is a directory");
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::exists(fs::symlink_status(parent, ec)))
    throw InputError(flag + " " + file.string() + ": folder " + parent.string() +
                     " does not exist");
  require_writable_folder(flag, file, parent);
  // an existing file must be replaceable: the folder is what matters (rename), but a FIFO or
  // a device in its place is not a file to replace
  const fs::file_status st = fs::symlink_status(file, ec);
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_symlink(st))
    throw InputError(flag + " " + file.string() + ": exists and is not a regular file");
}

void check_output_dir(const std::string& flag, const fs::path& dir) {
  if (dir.empty()) throw InputError(flag + ": needs a directory name");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(flag + " " + dir.string() + ": exists and is not a directory");
  require_writable_folder(flag, dir, nearest_existing(dir));
}

// ---- flags ----

std::uint64_t parse_seed(const std::string& flag, const std::string& text) {
  std::uint64_t v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto r = std::from_chars(b, e, v);
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || r.ec != std::errc() || r.ptr != e || v > static_cast<std::uint64_t>(INT64_MAX))
    throw InputError(flag + ": must be a whole number in [0, 9223372036854775807] (2^63 - 1, as "
                            "a scene's seed), got \"" + text + "\"");
  return v;
}

void SceneFlags::add_to(CLI::App& app) {
  app.add_option("--threads", threads,
                 "worker threads for each run's ticks (default: every core for run, cores / --jobs "
                 "for check and sweep); the results do not depend on it");
  app.add_option("--plugin", plugins,
                 "load controllers from this shared library first (repeatable; default: none)");
  app.add_option("--dt", dt_s, "tick length in seconds, in (0, 1] (default: the scene's dt_s)");
  app.add_option("--duration", duration_s,
                 "simulated seconds, in (0, 1e6] (default: the scene's duration_s)");
  app.add_option("--model", model,
                 "kinematic model: paper | pointmass (default: the scene's model, else paper)");
  app.add_option("--avoidance", avoidance,
                 "teammate avoidance: priority | mutual | none (default: the scene's, else "
                 "priority)");
  app.add_option("--controller", controller,
                 "who decides: a built-in controller (`uavsim controllers`; default: the scene's, "
                 "else apf)");
  app.add_option("--seed", seed_text,
                 "random seed in [0, 2^63-1] (default: the scene's seed, else 1). It feeds sweeps "
                 "and random draws only: the simulation itself is deterministic, so a scene "
                 "without a sweep block flies the same with any seed");
}

std::optional<std::uint64_t> SceneFlags::seed() const {
  if (!seed_text) return std::nullopt;
  return parse_seed("--seed", *seed_text);
}

SceneOverrides SceneFlags::overrides() const {
  if (threads < 0 || threads > 1024)
    throw InputError("--threads: must lie in [1, 1024] (0: the default), got " +
                     std::to_string(threads));
  const std::optional<std::uint64_t> s = seed();  // checked before plugins load
  load_plugins(plugins);  // before any scene names a controller they provide
  SceneOverrides o;
  o.dt_s = dt_s;
  o.duration_s = duration_s;
  o.model = model;
  o.avoidance = avoidance;
  o.controller = controller;
  o.seed = s;
  return o;
}

}  // namespace uavsim::cli
