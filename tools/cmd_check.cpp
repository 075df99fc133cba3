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
    std::error_code ec;
    if (paths->empty() && !fs::is_directory("scenes", ec))
      throw InputError(
          "check: no scene files given, and there is no scenes/ folder here to take them from ("
          "looked for " + (fs::current_path(ec) / "scenes" / "*.json").string() +
          "); name scene files or folders: uavsim check path/to/scenes [more.json ...]");
    const std::vector<fs::path> files =
        collect(paths->empty() ? std::vector<std::string>{"scenes"} : *paths);
    // a scene that does not load is an error, not a failure: the others still run, the report
    // names it, and the exit code is 2
    const SceneOverrides ov = flags->overrides();
    std::vector<CheckCase> cases(files.size());
    std::vector<std::uint8_t> done_flag(files.size(), 0);
    std::mutex mu;
    std::size_t done = 0;
    Progress bar("check", progress->show());
    RunOptions ro;
    ro.stop = &interrupted();
    ro.threads = flags->threads > 0 ? flags->threads : std::max(1, hardware_threads() / *jobs);
    parallel_for(files.size(), *jobs, [&](std::size_t k) {
      if (interrupted().load()) return false;
      CheckCase c = check_scene(files[k], ov, ro);
      if (c.loaded && !c.ran) return false;  // interrupted
      std::lock_guard<std::mutex> lock(mu);
      cases[k] = std::move(c);
      done_flag[k] = 1;
      bar.update(static_cast<std::int64_t>(++done), static_cast<std::int64_t>(files.size()),
                 cases[k].name);
      return true;
    });
    bar.finish();

    // in input order, whatever finished first
    std::size_t width = 5;
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (!done_flag[i]) {
        cases[i].name = files[i].stem().string();
        cases[i].file = files[i];
        cases[i].loaded = true;  // loaded or not, it was not reached: skipped
      }
      width = std::max(width, cases[i].name.size());
    }
    int passed = 0, failed = 0, missing = 0, errors = 0;
    for (const CheckCase& c : cases) {
      if (!c.loaded) {
        ++errors;
        std::printf("%-*s  ERROR %s\n", static_cast<int>(width), c.name.c_str(), c.error.c_str());
        continue;
      }
      if (!c.ran) {
        ++missing;
        std::printf("%-*s  ----  not run (interrupted)\n", static_cast<int>(width), c.name.c_str());
        continue;
      }
      (c.pass ? passed : failed)++;
      std::string figures;
      if (c.no_expectations) figures = "no expectations";
      for (const auto& r : c.rows)
        figures +=
            (figures.empty() ? "" : ", ") + r.figure + " " + r.measured + " " + with_op(r.expected);
      std::printf("%-*s  %s  %s\n", static_cast<int>(width), c.name.c_str(),
                  c.pass ? "PASS" : "FAIL", figures.c_str());
    }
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
    std::printf("\n%d passed, %d failed", passed, failed);
    if (errors) std::printf(", %d errors (scene files that did not load)", errors);
    if (missing) std::printf(", %d not run (interrupted)", missing);
    std::printf("\n");
    if (missing) {
      std::printf("INTERRUPTED: no JUnit report written\n");
      exit_code = 130;
      return;
    }
    if (!junit_file->empty()) {
      remove_stale_temp_files(*junit_file);
      write_file_atomic(*junit_file, junit_xml(cases));
    }
    exit_code = errors ? 2 : (failed ? 1 : 0);
  });
}

}  // namespace uavsim::cli
