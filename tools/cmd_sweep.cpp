// tools/cmd_sweep.cpp: `uavsim sweep SCENE --runs N --out DIR`: randomized start variants of a
// scene (sim/sweep.h), each run headless and checked against the scene's expect block.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "sim/atomic_file.h"
#include "sim/interrupt.h"
#include "sim/number_text.h"
#include "sim/recorder.h"
#include "sim/sweep.h"
#include "tools/commands.h"
#include "tools/sweep_ranks.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

namespace {

// a word safe to paste into a POSIX shell
std::string shell_quote(const std::string& s) {
  if (!s.empty() &&
      s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                          "_-./=:+,") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string fmt_g(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "sweep", "run randomized start variants of a scene (its \"sweep\" block) and check each");
  auto scene_path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto runs = std::make_shared<std::optional<int>>();
  auto jobs =
      std::make_shared<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  auto flags = std::make_shared<SceneFlags>();
  auto progress = std::make_shared<ProgressFlags>();
  cmd->add_option("scene", *scene_path, "scene file (JSON) with a \"sweep\" block")->required();
  cmd->add_option("--runs", *runs,
                  "number of variants (default: the sweep block's runs; valid 1..1000000)");
  cmd->add_option("--out", *out,
                  "output directory for sweep.json and sweep.csv (created if missing)")
      ->required();
  auto* jobs_opt = cmd->add_option(
      "-j,--jobs", *jobs,
      "worker threads (default: hardware threads; under mpirun or srun per rank, the machine's "
      "threads shared by its ranks); results do not depend on it");
  progress->add_to(*cmd);
  flags->add_to(*cmd);  // --seed is the sweep seed S: run k's variant seed is splitmix64(S, k)
  cmd->callback([=, &exit_code] {
    // this process alone, or one rank of an MPI job (mpirun, srun): tools/sweep_ranks.h
    const std::unique_ptr<SweepRanks> ranks = make_sweep_ranks();
    std::optional<Scene> loaded;
    int n = 0;
    const int n_jobs = jobs_opt->count() ? *jobs : ranks->default_jobs();
    const bool ok = ranks->agree([&] {
      if (ranks->root()) check_output_dir("--out", *out);  // before the scene is read
      {
        const AbortablePhase loading;  // nothing written yet: a signal may end the process here
        loaded.emplace(load_scene(*scene_path, flags->overrides()));
      }
      const SweepSpec& spec = sweep_spec(*loaded);
      n = runs->value_or(spec.runs);
      if (n < 1 || n > 1000000)
        throw InputError("--runs: must lie in [1, 1000000], got " + std::to_string(n));
      if (n_jobs < 1 || n_jobs > 1024)
        throw InputError("--jobs: must lie in [1, 1024], got " + std::to_string(n_jobs));
      if (ranks->root()) {
        prepare_out_dir("--out", *out);
        for (const char* f : {"sweep.json", "sweep.csv"})
          remove_stale_temp_files(fs::path(*out) / f);
      }
    });
    if (!ok) {
      exit_code = 2;  // another rank reported the bad input
      return;
    }
    const Scene& scene = *loaded;

    Progress bar("sweep " + scene.name, progress->show() && ranks->root());
    int failed_so_far = 0, skipped_so_far = 0;
    const SweepResult res = ranks->run(
        scene, n, scene.seed, n_jobs, &interrupted(),
        [&](int done, int total) {
          const std::string extra = "run " + std::to_string(done) + "/" + std::to_string(total) +
                                    ", " + std::to_string(failed_so_far) + " failed, " +
                                    std::to_string(skipped_so_far) + " skipped";
          bar.update(done, total, extra);
        },
        flags->threads,
        [&](const SweepRun& r) {
          failed_so_far += r.feasible && r.done && !r.pass;
          skipped_so_far += !r.feasible;
        });
    bar.finish();
    // rank 0 writes and reports; every rank exits with its code
    exit_code = ranks->root_only([&] {
    if (res.interrupted && ranks->distributed()) {
      std::printf("INTERRUPTED: the %d ranks stopped; nothing written (a sweep over MPI ranks is "
                  "all or nothing)\n",
                  ranks->size());
      return 130;
    }
    // files first, so an interrupted sweep still keeps what finished
    write_file_atomic(fs::path(*out) / "sweep.json", sweep_json(res).dump(2) + "\n");
    write_file_atomic(fs::path(*out) / "sweep.csv", sweep_csv(res));

    // the flags a replay needs besides the variant seed
    std::string replay_flags;
    if (flags->dt_s) replay_flags += " --dt " + exact_text(*flags->dt_s);
    if (flags->duration_s) replay_flags += " --duration " + exact_text(*flags->duration_s);
    if (flags->model) replay_flags += " --model " + shell_quote(*flags->model);
    if (flags->avoidance) replay_flags += " --avoidance " + shell_quote(*flags->avoidance);
    if (flags->controller) replay_flags += " --controller " + shell_quote(*flags->controller);

    int feasible = 0, failed = 0, collided = 0;
    for (const SweepRun& r : res.runs) {
      if (!r.feasible) continue;
      ++feasible;
      collided += r.metrics.collisions > 0;
      if (r.pass) continue;
      ++failed;
      std::printf("FAIL run %d (seed %llu):", r.index, static_cast<unsigned long long>(r.seed));
      for (const auto& row : r.rows)
        if (!row.pass)
          std::printf(" %s %s (want %s%s%s);", row.figure.c_str(), row.measured.c_str(),
                      (row.expected.find_first_of("<>=") == 0 ? row.expected : "== " + row.expected)
                          .c_str(),
                      row.where.empty() ? "" : ", ", row.where.c_str());
      std::printf("\n  replay: uavsim run %s --variant %llu%s --out out/replay-%d\n",
                  shell_quote(*scene_path).c_str(), static_cast<unsigned long long>(r.seed),
                  replay_flags.c_str(), r.index);
    }
    const nlohmann::json agg = sweep_json(res)["aggregate"];
    auto pct = [&](const char* key) {
      const auto& p = agg[key];
      auto g = [&](const char* k) {
        return p[k].is_null() ? std::string("-") : fmt_g(p[k].get<double>());
      };
      return g("p0") + " / " + g("p5") + " / " + g("p50") + " / " + g("p95");
    };
    std::printf("sweep %s: %zu of %d runs, %d feasible (%zu skipped), %d passed, %d failed\n",
                scene.name.c_str(), res.runs.size(), n, feasible, res.runs.size() - feasible,
                feasible - failed, failed);
    std::printf("collision rate %.4f (%d of %d feasible runs)\n",
                feasible ? static_cast<double>(collided) / feasible : 0.0, collided, feasible);
    std::printf("min separation m   p0/p5/p50/p95: %s\n", pct("min_separation_m").c_str());
    std::printf("assembly time s    p0/p5/p50/p95: %s (%d of %d assembled)\n",
                pct("assembly_time_s").c_str(), agg["assembled"].get<int>(), feasible);
    std::printf("wrote %s/sweep.json, %s/sweep.csv\n", out->c_str(), out->c_str());
    if (res.interrupted) {
      std::printf("INTERRUPTED: kept the %zu runs that finished; runs in flight were dropped\n",
                  res.runs.size());
      return 130;
    } else if (feasible == 0) {
      // nothing was checked: that is not a pass
      std::map<std::string, int> why;
      for (const SweepRun& r : res.runs) ++why[r.skip_reason];
      const auto top = std::max_element(why.begin(), why.end(), [](const auto& a, const auto& b) {
        return a.second < b.second;
      });
      std::printf(
          "NOTHING CHECKED: all %zu variants were infeasible, so no run was flown; most often "
          "(%d of %zu): %s\n  loosen the scene's sweep block (smaller jitter, smaller "
          "min_start_separation_m or min_time_to_conflict_s) or spread its starts\n",
          res.runs.size(), top->second, res.runs.size(), top->first.c_str());
      std::fprintf(stderr, "uavsim: error: sweep %s: every variant was infeasible; nothing was "
                           "checked\n", scene.name.c_str());
      return 1;
    }
    return failed ? 1 : 0;
    });
  });
}

}  // namespace uavsim::cli
