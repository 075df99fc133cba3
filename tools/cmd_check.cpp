// tools/cmd_check.cpp: `uavsim check [SCENE|DIR ...]`: the scene regression suite. Every scene
// runs headless and is compared with its expect block; a scene without one fails ("no
// expectations"), so every shipped scene must state what it achieves.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "sim/atomic_file.h"
#include "sim/check.h"
#include "sim/expect.h"
#include "sim/parallel.h"
#include "sim/runner.h"
#include "tools/commands.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

namespace {

// scene files named on the command line: a file as given, a directory's *.json (not recursing,
// so scenes/bad/ is skipped), sorted by name
std::vector<fs::path> collect(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<fs::path> here;
      for (const auto& e : fs::directory_iterator(a, ec))
        if (e.is_regular_file() && e.path().extension() == ".json") here.push_back(e.path());
      if (ec) throw InputError(a + ": cannot list directory: " + ec.message());
      std::sort(here.begin(), here.end());
      if (here.empty()) throw InputError(a + ": directory holds no *.json scene files");
      out.insert(out.end(), here.begin(), here.end());
    } else {
      out.emplace_back(a);  // load_scene names a missing file
    }
  }
  return out;
}

// runs every file (in parallel, `jobs` at a time); a case not reached (interrupted) stays
// default-constructed and its done flag 0
struct CheckRun {
  std::vector<CheckCase> cases;
  std::vector<std::uint8_t> done;
};

CheckRun run_all(const std::vector<fs::path>& files, const SceneOverrides& ov, int jobs,
                 int threads, bool show_progress) {
  CheckRun out;
  out.cases.resize(files.size());
  out.done.assign(files.size(), 0);
  std::mutex mu;
  std::size_t done = 0;
  Progress bar("check", show_progress);
  RunOptions ro;
  ro.stop = &interrupted();
  ro.threads = threads > 0 ? threads : std::max(1, hardware_threads() / jobs);
  parallel_for(files.size(), jobs, [&](std::size_t k) {
    if (interrupted().load()) return false;
    CheckCase c = check_scene(files[k], ov, ro);
    if (c.loaded && !c.ran) return false;  // interrupted
    std::lock_guard<std::mutex> lock(mu);
    out.cases[k] = std::move(c);
    out.done[k] = 1;
    bar.update(static_cast<std::int64_t>(++done), static_cast<std::int64_t>(files.size()),
               out.cases[k].name);
    return true;
  });
  bar.finish();
  // cases not reached are named after their file: loaded or not, they were skipped
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (out.done[i]) continue;
    out.cases[i].name = files[i].stem().string();
    out.cases[i].file = files[i];
    out.cases[i].loaded = true;
  }
  return out;
}

struct Tally {
  int passed = 0, failed = 0, missing = 0, errors = 0;
};

// one line per scene, in input order, whatever finished first
Tally print_table(const std::vector<CheckCase>& cases) {
  std::size_t width = 5;
  for (const CheckCase& c : cases) width = std::max(width, c.name.size());
  const int w = static_cast<int>(width);
  Tally t;
  for (const CheckCase& c : cases) {
    if (!c.loaded) {
      ++t.errors;
      std::printf("%-*s  ERROR %s\n", w, c.name.c_str(), c.error.c_str());
      continue;
    }
    if (!c.ran) {
      ++t.missing;
      std::printf("%-*s  ----  not run (interrupted)\n", w, c.name.c_str());
      continue;
    }
    (c.pass ? t.passed : t.failed)++;
    std::string figures;
    if (c.no_expectations) figures = "no expectations";
    for (const auto& r : c.rows)
      figures +=
          (figures.empty() ? "" : ", ") + r.figure + " " + r.measured + " " + with_op(r.expected);
    std::printf("%-*s  %s  %s\n", w, c.name.c_str(), c.pass ? "PASS" : "FAIL", figures.c_str());
  }
  return t;
}

// every failed expectation, with its scene file
void print_failures(const std::vector<CheckCase>& cases) {
  bool header = false;
  for (const CheckCase& c : cases) {
    if (!c.ran || c.pass) continue;
    if (!header) std::printf("\nfailures:\n");
    header = true;
    if (c.no_expectations)
      std::printf("  %s (%s): no expectations (add an \"expect\" block)\n", c.name.c_str(),
                  c.file.string().c_str());
    for (const auto& r : c.rows)
      if (!r.pass)
        std::printf("  %s (%s): %s\n", c.name.c_str(), c.file.string().c_str(),
                    row_text(r).c_str());
  }
}

void print_totals(const Tally& t) {
  std::printf("\n%d passed, %d failed", t.passed, t.failed);
  if (t.errors) std::printf(", %d errors (scene files that did not load)", t.errors);
  if (t.missing) std::printf(", %d not run (interrupted)", t.missing);
  std::printf("\n");
}

// the scene files to check: those named, or scenes/ here (an error naming where it looked)
std::vector<fs::path> scene_files(const std::vector<std::string>& paths) {
  std::error_code ec;
  if (paths.empty() && !fs::is_directory("scenes", ec))
    throw InputError(
        "check: no scene files given, and there is no scenes/ folder here to take them from ("
        "looked for " + (fs::current_path(ec) / "scenes" / "*.json").string() +
        "); name scene files or folders: uavsim check path/to/scenes [more.json ...]");
  if (!paths.empty()) return collect(paths);
  const std::vector<std::string> here(1, "scenes");
  return collect(here);
}

}  // namespace

void add_check_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "check", "run scenes and compare each with its expect block (regression suite)");
  auto paths = std::make_shared<std::vector<std::string>>();
  auto junit_file = std::make_shared<std::string>();
  auto jobs =
      std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto flags = std::make_shared<SceneFlags>();
  auto progress = std::make_shared<ProgressFlags>();
  cmd->add_option("scenes", *paths,
                  "scene files or directories (default: scenes/; *.json directly in a directory)");
  cmd->add_option("--junit", *junit_file,
                  "also write a JUnit XML report to this file (default: none)");
  cmd->add_option(
      "-j,--jobs", *jobs,
      "scenes run in parallel (default: hardware threads); output does not depend on it");
  progress->add_to(*cmd);
  flags->add_to(*cmd);
  cmd->callback([=, &exit_code] {
    if (*jobs < 1 || *jobs > 1024)
      throw InputError("--jobs: must lie in [1, 1024], got " + std::to_string(*jobs));
    // the report's place before any scene runs
    if (!junit_file->empty()) check_output_file("--junit", *junit_file);
    if (flags->seed_text)
      std::fprintf(stderr,
                   "uavsim: warning: --seed has no effect on check: each scene is flown as "
                   "written, and the simulation is deterministic\n");
    const std::vector<fs::path> files = scene_files(*paths);
    // a scene that does not load is an error, not a failure: the others still run, the report
    // names it, and the exit code is 2
    const CheckRun run =
        run_all(files, flags->overrides(), *jobs, flags->threads, progress->show());
    const Tally t = print_table(run.cases);
    print_failures(run.cases);
    print_totals(t);
    if (t.missing) {
      std::printf("INTERRUPTED: no JUnit report written\n");
      exit_code = 130;
      return;
    }
    if (!junit_file->empty()) {
      remove_stale_temp_files(*junit_file);
      write_file_atomic(*junit_file, junit_xml(run.cases));
    }
    exit_code = t.errors ? 2 : (t.failed ? 1 : 0);
  });
}

}  // namespace uavsim::cli
