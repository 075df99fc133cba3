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
#include "sim/expect.h"
#include "sim/parallel.h"
#include "sim/recorder.h"
#include "sim/runner.h"
#include "sim/sim.h"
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

struct Outcome {
  bool ran = false;  // false: not reached before Ctrl-C
  Metrics metrics;
  std::vector<ExpectResult> rows;
  bool pass = false;
  bool no_expectations = false;
};

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      default:
        // control characters other than tab and newline are not allowed in XML 1.0
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t')
          o += ' ';
        else
          o += c;
    }
  }
  return o;
}

// "5" -> "== 5"; "<= 0", ">= 100" as they are
std::string with_op(const std::string& expected) {
  return expected.find_first_of("<>=") == 0 ? expected : "== " + expected;
}

std::string row_text(const ExpectResult& r) {
  return r.figure + " " + r.measured + " (want " + with_op(r.expected) + ")" +
         (r.where.empty() ? "" : ", " + r.where);
}

std::string failure_text(const Outcome& o) {
  if (o.no_expectations) return "no expectations: the scene has no (or an empty) \"expect\" block";
  std::string s;
  for (const auto& r : o.rows)
    if (!r.pass) s += (s.empty() ? "" : "\n") + row_text(r);
  return s;
}

std::string junit(const std::vector<Scene>& scenes, const std::vector<Outcome>& outs) {
  int failures = 0;
  for (const auto& o : outs) failures += !o.pass;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites tests=\"" + std::to_string(outs.size()) + "\" failures=\"" +
       std::to_string(failures) + "\">\n";
  x += "  <testsuite name=\"uavsim check\" tests=\"" + std::to_string(outs.size()) +
       "\" failures=\"" + std::to_string(failures) + "\">\n";
  for (std::size_t i = 0; i < outs.size(); ++i) {
    // no wall times: the file is the same for any --jobs
    x += "    <testcase classname=\"scenes\" name=\"" + xml_escape(scenes[i].name) + "\" file=\"" +
         xml_escape(scenes[i].file.string()) + "\"";
    if (outs[i].pass) {
      x += "/>\n";
      continue;
    }
    const std::string msg = failure_text(outs[i]);
    const auto nl = msg.find('\n');
    x += ">\n      <failure message=\"" +
         xml_escape(nl == std::string::npos ? msg : msg.substr(0, nl) + " ...") + "\">" +
         xml_escape(msg) + "</failure>\n    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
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
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("scenes", *paths,
                  "scene files or directories (default: scenes/; *.json directly in a directory)");
  cmd->add_option("--junit", *junit_file, "also write a JUnit XML report to this file");
  cmd->add_option(
      "-j,--jobs", *jobs,
      "scenes run in parallel (default: hardware threads); output does not depend on it");
  cmd->add_flag("-q,--quiet", *quiet, "no progress output");
  flags->add_to(*cmd);
  cmd->callback([=, &exit_code] {
    if (*jobs < 1 || *jobs > 1024)
      throw InputError("--jobs: must lie in [1, 1024], got " + std::to_string(*jobs));
    const std::vector<fs::path> files =
        collect(paths->empty() ? std::vector<std::string>{"scenes"} : *paths);
    if (!junit_file->empty()) {
      std::error_code ec;
      const fs::path jf(*junit_file);
      const fs::path parent = jf.has_parent_path() ? jf.parent_path() : fs::path(".");
      if (fs::is_directory(jf, ec)) throw InputError("--junit " + *junit_file + ": is a directory");
      if (!fs::is_directory(parent, ec))
        throw InputError("--junit " + *junit_file + ": folder " + parent.string() +
                         " does not exist");
    }
    // every scene is loaded before anything runs: a bad file is reported alone (exit 2)
    std::vector<Scene> scenes;
    scenes.reserve(files.size());
    for (const auto& f : files) scenes.push_back(load_scene(f, flags->overrides()));

    std::vector<Outcome> outs(scenes.size());
    std::mutex mu;
    std::size_t done = 0;
    Progress bar("check", *quiet);
    parallel_for(scenes.size(), *jobs, [&](std::size_t k) {
      if (interrupted().load()) return false;
      Outcome o;
      o.metrics = run_headless(scenes[k], &interrupted());
      if (!o.metrics.completed && o.metrics.stop_reason == "interrupted") return false;
      o.ran = true;
      o.no_expectations = scenes[k].expect.empty();
      o.rows = check_expectations(scenes[k], o.metrics);
      o.pass = !o.no_expectations && all_pass(o.rows);
      std::lock_guard<std::mutex> lock(mu);
      outs[k] = std::move(o);
      bar.update(static_cast<std::int64_t>(++done), static_cast<std::int64_t>(scenes.size()),
                 scenes[k].name);
      return true;
    });
    bar.finish();

    // in input order, whatever finished first
    std::size_t width = 5;
    for (const auto& s : scenes) width = std::max(width, s.name.size());
    int passed = 0, failed = 0, missing = 0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const Outcome& o = outs[i];
      if (!o.ran) {
        ++missing;
        std::printf("%-*s  ----  not run (interrupted)\n", static_cast<int>(width),
                    scenes[i].name.c_str());
        continue;
      }
      (o.pass ? passed : failed)++;
      std::string figures;
      if (o.no_expectations) figures = "no expectations";
      for (const auto& r : o.rows)
        figures +=
            (figures.empty() ? "" : ", ") + r.figure + " " + r.measured + " " + with_op(r.expected);
      std::printf("%-*s  %s  %s\n", static_cast<int>(width), scenes[i].name.c_str(),
                  o.pass ? "PASS" : "FAIL", figures.c_str());
    }
    bool header = false;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const Outcome& o = outs[i];
      if (!o.ran || o.pass) continue;
      if (!header) std::printf("\nfailures:\n");
      header = true;
      if (o.no_expectations)
        std::printf("  %s (%s): no expectations (add an \"expect\" block)\n",
                    scenes[i].name.c_str(), scenes[i].file.string().c_str());
      for (const auto& r : o.rows)
        if (!r.pass)
          std::printf("  %s (%s): %s\n", scenes[i].name.c_str(), scenes[i].file.string().c_str(),
                      row_text(r).c_str());
    }
    std::printf("\n%d passed, %d failed", passed, failed);
    if (missing) std::printf(", %d not run (interrupted)", missing);
    std::printf("\n");
    if (missing) {
      std::printf("INTERRUPTED: no JUnit report written\n");
      exit_code = 130;
      return;
    }
    if (!junit_file->empty()) write_file_atomic(*junit_file, junit(scenes, outs));
    exit_code = failed ? 1 : 0;
  });
}

}  // namespace uavsim::cli
