// tools/cmd_study.cpp: `uavsim study priority SCENE --out DIR`: the scene flown under every
// (or N random) avoidance priority orders and under mutual avoidance and none (sim/study.h);
// DIR/study.json, study.csv and study.png (drawn by tools/plot_study.py).
//
// Every file is written after every run has finished, each atomically; an interrupted study
// writes nothing. Bad input exits 2 before any run.
#include <fcntl.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "sim/atomic_file.h"
#include "sim/study.h"
#include "tools/commands.h"

extern char** environ;

namespace uavsim::cli {

namespace fs = std::filesystem;
using nlohmann::json;

#ifndef UAVSIM_TOOLS_DIR
#define UAVSIM_TOOLS_DIR "tools"
#endif

namespace {

// ---- the plotter: tools/plot_study.py on Debian's python3 (which has numpy and matplotlib)

struct Plotter {
  std::string python, script;
};

Plotter find_plotter() {
  Plotter p;
  const char* py = std::getenv("UAVSIM_PYTHON");
  p.python = py && *py ? py : (::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3");
  const char* sc = std::getenv("UAVSIM_PLOT_STUDY");
  p.script = sc && *sc ? sc : std::string(UAVSIM_TOOLS_DIR) + "/plot_study.py";
  return p;
}

// runs python script args...; the exit status (-1: could not start, 128 + n: killed by signal n)
int run_plotter(const Plotter& p, const std::vector<std::string>& args, bool quiet_stdout) {
  std::vector<std::string> words = {p.python, p.script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (quiet_stdout) posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, p.python.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// the bytes of study.png drawn from `study` (a failure: empty, with why in *error)
std::string draw_plot(const Plotter& p, const std::string& study, std::string* error) {
  std::string dir = (fs::temp_directory_path() / "uavsim-study-XXXXXX").string();
  if (!::mkdtemp(dir.data())) {
    *error = "cannot create a temporary folder for the plot";
    return {};
  }
  const fs::path in = fs::path(dir) / "study.json", out = fs::path(dir) / "study.png";
  std::string png;
  {
    std::ofstream f(in, std::ios::binary);
    f << study;
  }
  const int rc = run_plotter(p, {in.string(), "--out", out.string()}, true);
  if (rc == 0) {
    std::ifstream f(out, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    png = ss.str();
  }
  if (png.empty())
    *error = p.script + " exited with status " + std::to_string(rc) +
             (rc == -1 ? " (could not start " + p.python + ")" : "");
  std::error_code ec;
  fs::remove_all(dir, ec);
  return png;
}

// DIR as it was before the study, when the study made it and wrote nothing into it
void remove_if_made_and_empty(bool made, const fs::path& dir) {
  std::error_code ec;
  if (made && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

// ---- the summary on stdout

std::string value_text(const json& v, const char* unit) {
  if (v.is_null()) return "-";
  char b[48];
  if (v.is_number_integer())
    std::snprintf(b, sizeof b, "%lld", static_cast<long long>(v.get<std::int64_t>()));
  else
    std::snprintf(b, sizeof b, "%.1f", v.get<double>());
  std::string s = b;
  if (*unit) {
    s += ' ';
    s += unit;
  }
  return s;
}

// "lead>wing3>wing1>wing2>wing4"; long orders abbreviated to their head
std::string order_text(const json& ids) {
  std::string s;
  const std::size_t shown = ids.size() <= 12 ? ids.size() : 8;
  for (std::size_t k = 0; k < shown; ++k) {
    if (k) s += '>';
    s += ids[k].get<std::string>();
  }
  if (shown < ids.size()) s += ">... (" + std::to_string(ids.size()) + " UAVs)";
  return s;
}

void print_summary(const json& j, const std::string& out) {
  const json& o = j["orders"];
  std::printf("study priority %s: %zu %s orders of %s under %s, and mutual and none; %g s each\n",
              j["scene"].get<std::string>().c_str(), o["count"].get<std::size_t>(),
              o["mode"] == "all" ? "(all)" : "random",
              o["fixed"].empty() ? "every UAV" : "the wingmen (lead plane first)",
              j["avoidance"].get<std::string>().c_str(), j["duration_s"].get<double>());
  std::printf("%-22s %-18s %-12s %-18s %-12s %-26s %-10s\n", "figure", "best [order]", "median",
              "worst [order]", "scene order", "mutual (orders >/=/<)", "none");
  for (const json& f : j["figures"]) {
    const std::string name = f["name"].get<std::string>();
    const std::string unit = f["unit"].get<std::string>();
    const json& a = j["aggregate"][name];
    if (a["best"].is_null()) continue;
    if (a["measured"].get<int>() == 0) {
      std::printf("%-22s not measured in any order (mutual: %s, none: %s)\n", name.c_str(),
                  a.contains("mutual") ? value_text(a["mutual"]["value"], unit.c_str()).c_str() : "-",
                  a.contains("none") ? value_text(a["none"]["value"], unit.c_str()).c_str() : "-");
      continue;
    }
    auto at = [&](const json& p) {
      std::string s = value_text(p["value"], unit.c_str());
      s += " [";
      s += std::to_string(p["index"].get<int>());
      s += ']';
      return s;
    };
    std::string scene = a.contains("scene_order")
                            ? value_text(a["scene_order"]["value"], unit.c_str())
                            : std::string("-");
    std::string mutual = "-", none = "-";
    if (a.contains("mutual"))
      mutual = value_text(a["mutual"]["value"], unit.c_str()) + " (" +
               std::to_string(a["mutual"]["orders_better"].get<int>()) + "/" +
               std::to_string(a["mutual"]["orders_same"].get<int>()) + "/" +
               std::to_string(a["mutual"]["orders_worse"].get<int>()) + ")";
    if (a.contains("none")) none = value_text(a["none"]["value"], unit.c_str());
    std::printf("%-22s %-18s %-12s %-18s %-12s %-26s %-10s\n", name.c_str(), at(a["best"]).c_str(),
                value_text(a["median"]["value"], unit.c_str()).c_str(), at(a["worst"]).c_str(),
                scene.c_str(), mutual.c_str(), none.c_str());
  }
  std::printf("orders [index]:\n");
  for (const char* key : {"min_separation_m", "assembly_time_s", "formation_error_rms_m"}) {
    const json& a = j["aggregate"][key];
    if (a["best"].is_null() || a["measured"].get<int>() == 0) continue;
    std::printf("  %s best  [%d] %s\n", key, a["best"]["index"].get<int>(),
                order_text(a["best"]["order"]).c_str());
    std::printf("  %s worst [%d] %s\n", key, a["worst"]["index"].get<int>(),
                order_text(a["worst"]["order"]).c_str());
  }
  std::printf("wrote %s/study.json, %s/study.csv\n", out.c_str(), out.c_str());
}

// ---- the command

// the command line of `uavsim study priority`, shared by its options and its callback
struct StudyArgs {
  std::string scene_path, out, orders_arg = "all";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  SceneFlags flags;
  bool quiet = false, no_plot = false;
};

// declares the study's arguments and flags, bound to *a
void add_study_options(CLI::App& cmd, StudyArgs& a) {
  cmd.add_option("scene", a.scene_path, "scene file (JSON)")->required();
  cmd.add_option("--out", a.out,
                 "output directory for study.json, study.csv and study.png (created if missing)")
      ->required();
  cmd.add_option("--orders", a.orders_arg,
                 "all: every order of the wingmen (or of every UAV without a formation; at most "
                 "8 permuted UAVs); N: N distinct random orders drawn from --seed")
      ->capture_default_str();
  cmd.add_option("-j,--jobs", a.jobs,
                 "runs in parallel (default: hardware threads); results do not depend on it");
  cmd.add_flag("-q,--quiet", a.quiet, "no progress output");
  cmd.add_flag("--no-plot", a.no_plot, "write study.json and study.csv only (no python needed)");
  // --seed is the study seed (random orders) and the runs' scene seed; --avoidance the rule the
  // orders are flown under (priority or priority_all; mutual and none are always flown)
  a.flags.add_to(cmd);
}

// --avoidance, when given: the rule the orders fly under (priority or priority_all only)
Avoidance ordered_avoidance_flag(const SceneFlags& flags) {
  Avoidance ordered = Avoidance::kPriority;
  if (flags.avoidance &&
      (!parse_avoidance(*flags.avoidance, &ordered) ||
       (ordered != Avoidance::kPriority && ordered != Avoidance::kPriorityAll)))
    throw InputError("--avoidance: the orders fly under priority or priority_all (mutual and "
                     "none are always flown as baselines), got '" + *flags.avoidance + "'");
  return ordered;
}

// --orders: "all" orders of the scene, or that many random ones drawn from the scene's seed
StudyOrders parse_orders(const std::string& arg, const Scene& scene) {
  if (arg == "all") return all_orders(scene);
  int n = 0;
  const char* b = arg.c_str();
  const auto [p, ec] = std::from_chars(b, b + arg.size(), n);
  if (ec != std::errc() || p != b + arg.size())
    throw InputError("--orders: must be \"all\" or a number of random orders, got '" + arg + "'");
  return random_orders(scene, n, scene.seed);
}

// the plotter is there and runs (numpy and matplotlib), or the study stops before any run
void check_plotter(const Plotter& plotter) {
  std::error_code ec;
  if (!fs::is_regular_file(plotter.script, ec))
    throw InputError("study.png: the plotter " + plotter.script +
                     " is missing (set UAVSIM_PLOT_STUDY), or pass --no-plot");
  if (run_plotter(plotter, {"--check"}, true) != 0)
    throw InputError("study.png: " + plotter.script + " cannot run on " + plotter.python +
                     " (it needs numpy and matplotlib: apt-get install python3-matplotlib; "
                     "or set UAVSIM_PYTHON), or pass --no-plot");
}

// what a checked input gives the runs and the files
struct StudyInput {
  Scene scene;
  Avoidance ordered = Avoidance::kPriority;
  StudyOrders orders;
  Plotter plotter;
  bool made_dir = false;  // --out did not exist before
};

// everything that can be wrong with the input, in this order, before any run: --avoidance,
// --jobs, the scene, --orders, the plotter, --out and the files in it
StudyInput check_study_input(const StudyArgs& a) {
  StudyInput in;
  in.ordered = ordered_avoidance_flag(a.flags);
  if (a.jobs < 1 || a.jobs > 1024)
    throw InputError("--jobs: must lie in [1, 1024], got " + std::to_string(a.jobs));
  in.scene = load_scene(a.scene_path, a.flags.overrides());
  if (!a.flags.avoidance)
    in.ordered = in.scene.mission.has_formation() && in.scene.avoidance != Avoidance::kPriorityAll
                     ? Avoidance::kPriority
                     : Avoidance::kPriorityAll;
  in.orders = parse_orders(a.orders_arg, in.scene);
  in.plotter = find_plotter();
  if (!a.no_plot) check_plotter(in.plotter);
  in.made_dir = prepare_out_dir("--out", a.out);
  for (const char* name : {"study.json", "study.csv", "study.png"})
    check_output_file("--out", fs::path(a.out) / name);
  return in;
}

// the files, each atomically, once everything is known: study.png drawn first (an interrupt
// while drawing writes nothing), then the set written; the exit code
int write_study(const StudyArgs& a, const StudyInput& in, const StudyResult& res) {
  const json j = study_json(res);
  const std::string text = j.dump(2) + "\n";
  std::string png, plot_error;
  if (!a.no_plot) {
    png = draw_plot(in.plotter, text, &plot_error);
    if (interrupted().load()) {
      std::printf("INTERRUPTED while drawing study.png; nothing written\n");
      remove_if_made_and_empty(in.made_dir, a.out);
      return 130;
    }
  }
  // as a set: every file is written before any is moved into place
  const std::string csv = study_csv(res);
  std::vector<std::pair<fs::path, std::string_view>> files = {
      {fs::path(a.out) / "study.csv", csv}};
  if (!png.empty()) files.emplace_back(fs::path(a.out) / "study.png", png);
  files.emplace_back(fs::path(a.out) / "study.json", text);  // last: its presence means done
  write_files_atomic(files);
  print_summary(j, a.out);
  if (!png.empty()) std::printf("wrote %s/study.png\n", a.out.c_str());
  if (!a.no_plot && png.empty()) {
    std::fprintf(stderr, "uavsim: error: study.png: %s\n", plot_error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void add_study_command(CLI::App& app, int& exit_code) {
  auto* study = app.add_subcommand(
      "study", "experiments over many runs of one scene (priority: avoidance priority orders)");
  study->require_subcommand(1);
  auto* cmd = study->add_subcommand(
      "priority",
      "fly a scene under every (or N random) avoidance priority orders, and under mutual and "
      "none; compare collisions, separation, assembly, formation error, paths, arrivals");
  auto a = std::make_shared<StudyArgs>();
  add_study_options(*cmd, *a);
  cmd->callback([a, &exit_code] {
    const StudyInput in = check_study_input(*a);
    Progress bar("study " + in.scene.name, a->quiet || ::isatty(2) == 0);
    const StudyResult res =
        run_priority_study(in.scene, in.orders, in.ordered, a->jobs, a->flags.threads,
                           &interrupted(), [&](int done, int total) { bar.update(done, total); });
    bar.finish();
    if (res.interrupted || interrupted().load()) {
      std::printf("INTERRUPTED: %zu of %zu runs finished; nothing written\n",
                  res.runs.size() + res.mutual.has_value() + res.none.has_value(),
                  in.orders.orders.size() + 2);
      remove_if_made_and_empty(in.made_dir, a->out);
      exit_code = 130;
      return;
    }
    exit_code = write_study(*a, in, res);
  });
}

}  // namespace uavsim::cli
