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

// the command line of `uavsim sweep`, shared by its options and its callback
struct SweepArgs {
  std::string scene_path, out;
  std::optional<int> runs;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::Option* jobs_opt = nullptr;  // given or not: the default depends on the ranks
  SceneFlags flags;
  ProgressFlags progress;
};

// declares the sweep's arguments and flags, bound to *a
void add_sweep_options(CLI::App& cmd, SweepArgs& a) {
  cmd.add_option("scene", a.scene_path, "scene file (JSON) with a \"sweep\" block")->required();
  cmd.add_option("--runs", a.runs,
                 "number of variants (default: the sweep block's runs; valid 1..1000000)");
  cmd.add_option("--out", a.out,
                 "output directory for sweep.json and sweep.csv (created if missing)")
      ->required();
  a.jobs_opt = cmd.add_option(
      "-j,--jobs", a.jobs,
      "worker threads (default: hardware threads; under mpirun or srun per rank, the machine's "
      "threads shared by its ranks); results do not depend on it");
  a.progress.add_to(cmd);
  a.flags.add_to(cmd);  // --seed is the sweep seed S: run k's variant seed is splitmix64(S, k)
}

// every check of the input, on every rank, before any run: the output folder (rank 0), the
// scene, --runs and --jobs; rank 0 then prepares the folder. Sets *loaded and *n.
void load_and_check(const SweepArgs& a, const SweepRanks& ranks, int n_jobs,
                    std::optional<Scene>* loaded, int* n) {
  if (ranks.root()) check_output_dir("--out", a.out);  // before the scene is read
  {
    const AbortablePhase loading;  // nothing written yet: a signal may end the process here
    loaded->emplace(load_scene(a.scene_path, a.flags.overrides()));
  }
  const SweepSpec& spec = sweep_spec(**loaded);
  *n = a.runs.value_or(spec.runs);
  if (*n < 1 || *n > 1000000)
    throw InputError("--runs: must lie in [1, 1000000], got " + std::to_string(*n));
  if (n_jobs < 1 || n_jobs > 1024)
    throw InputError("--jobs: must lie in [1, 1024], got " + std::to_string(n_jobs));
  if (ranks.root()) {
    prepare_out_dir("--out", a.out);
    for (const char* f : {"sweep.json", "sweep.csv"}) remove_stale_temp_files(fs::path(a.out) / f);
  }
}

// flies the n variants (over the ranks), with a progress bar on rank 0 counting failures and
// skips as they come
SweepResult run_variants(const SweepArgs& a, SweepRanks& ranks, const Scene& scene, int n,
                         int n_jobs) {
  Progress bar("sweep " + scene.name, a.progress.show() && ranks.root());
  int failed_so_far = 0, skipped_so_far = 0;
  const SweepResult res = ranks.run(
      scene, n, scene.seed, n_jobs, &interrupted(),
      [&](int done, int total) {
        const std::string extra = "run " + std::to_string(done) + "/" + std::to_string(total) +
                                  ", " + std::to_string(failed_so_far) + " failed, " +
                                  std::to_string(skipped_so_far) + " skipped";
        bar.update(done, total, extra);
      },
      a.flags.threads,
      [&](const SweepRun& r) {
        failed_so_far += r.feasible && r.done && !r.pass;
        skipped_so_far += !r.feasible;
      });
  bar.finish();
  return res;
}

// the flags a replay needs besides the variant seed
std::string replay_flags(const SceneFlags& flags) {
  std::string s;
  if (flags.dt_s) s += " --dt " + exact_text(*flags.dt_s);
  if (flags.duration_s) s += " --duration " + exact_text(*flags.duration_s);
  if (flags.model) s += " --model " + shell_quote(*flags.model);
  if (flags.avoidance) s += " --avoidance " + shell_quote(*flags.avoidance);
  if (flags.controller) s += " --controller " + shell_quote(*flags.controller);
  return s;
}

// the feasible runs, and of them the failed and the collided ones
struct SweepTally {
  int feasible = 0, failed = 0, collided = 0;
};

// one FAIL line per failed run (its failed rows) with the command that replays it; the counts
SweepTally print_failed_runs(const SweepResult& res, const std::string& scene_path,
                             const std::string& replay) {
  SweepTally t;
  for (const SweepRun& r : res.runs) {
    if (!r.feasible) continue;
    ++t.feasible;
    t.collided += r.metrics.collisions > 0;
    if (r.pass) continue;
    ++t.failed;
    std::printf("FAIL run %d (seed %llu):", r.index, static_cast<unsigned long long>(r.seed));
    for (const auto& row : r.rows)
      if (!row.pass)
        std::printf(" %s %s (want %s%s%s);", row.figure.c_str(), row.measured.c_str(),
                    (row.expected.find_first_of("<>=") == 0 ? row.expected : "== " + row.expected)
                        .c_str(),
                    row.where.empty() ? "" : ", ", row.where.c_str());
    std::printf("\n  replay: uavsim run %s --variant %llu%s --out out/replay-%d\n",
                shell_quote(scene_path).c_str(), static_cast<unsigned long long>(r.seed),
                replay.c_str(), r.index);
  }
  return t;
}

// the summary: runs, collision rate, separation and assembly percentiles, the files written
void print_sweep_summary(const SweepResult& res, const Scene& scene, int n, const SweepTally& t,
                         const std::string& out) {
  const nlohmann::json agg = sweep_json(res)["aggregate"];
  auto pct = [&](const char* key) {
    const auto& p = agg[key];
    auto g = [&](const char* k) {
      return p[k].is_null() ? std::string("-") : fmt_g(p[k].get<double>());
    };
    return g("p0") + " / " + g("p5") + " / " + g("p50") + " / " + g("p95");
  };
  std::printf("sweep %s: %zu of %d runs, %d feasible (%zu skipped), %d passed, %d failed\n",
              scene.name.c_str(), res.runs.size(), n, t.feasible, res.runs.size() - t.feasible,
              t.feasible - t.failed, t.failed);
  std::printf("collision rate %.4f (%d of %d feasible runs)\n",
              t.feasible ? static_cast<double>(t.collided) / t.feasible : 0.0, t.collided,
              t.feasible);
  std::printf("min separation m   p0/p5/p50/p95: %s\n", pct("min_separation_m").c_str());
  std::printf("assembly time s    p0/p5/p50/p95: %s (%d of %d assembled)\n",
              pct("assembly_time_s").c_str(), agg["assembled"].get<int>(), t.feasible);
  std::printf("wrote %s/sweep.json, %s/sweep.csv\n", out.c_str(), out.c_str());
}

// every variant was infeasible: nothing was checked, which is not a pass; says the most common
// reason and how to loosen the sweep block
void print_nothing_checked(const SweepResult& res, const Scene& scene) {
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
}

// rank 0's part once the runs are done: the files, the report, the exit code
int write_and_report(const SweepArgs& a, const SweepRanks& ranks, const Scene& scene, int n,
                     const SweepResult& res) {
  if (res.interrupted && ranks.distributed()) {
    std::printf("INTERRUPTED: the %d ranks stopped; nothing written (a sweep over MPI ranks is "
                "all or nothing)\n",
                ranks.size());
    return 130;
  }
  // files first, so an interrupted sweep still keeps what finished
  write_file_atomic(fs::path(a.out) / "sweep.json", sweep_json(res).dump(2) + "\n");
  write_file_atomic(fs::path(a.out) / "sweep.csv", sweep_csv(res));
  const SweepTally t = print_failed_runs(res, a.scene_path, replay_flags(a.flags));
  print_sweep_summary(res, scene, n, t, a.out);
  if (res.interrupted) {
    std::printf("INTERRUPTED: kept the %zu runs that finished; runs in flight were dropped\n",
                res.runs.size());
    return 130;
  }
  if (t.feasible == 0) {
    print_nothing_checked(res, scene);
    return 1;
  }
  return t.failed ? 1 : 0;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "sweep", "run randomized start variants of a scene (its \"sweep\" block) and check each");
  auto a = std::make_shared<SweepArgs>();
  add_sweep_options(*cmd, *a);
  cmd->callback([a, &exit_code] {
    // this process alone, or one rank of an MPI job (mpirun, srun): tools/sweep_ranks.h
    const std::unique_ptr<SweepRanks> ranks = make_sweep_ranks();
    std::optional<Scene> loaded;
    int n = 0;
    const int n_jobs = a->jobs_opt->count() ? a->jobs : ranks->default_jobs();
    if (!ranks->agree([&] { load_and_check(*a, *ranks, n_jobs, &loaded, &n); })) {
      exit_code = 2;  // another rank reported the bad input
      return;
    }
    const SweepResult res = run_variants(*a, *ranks, *loaded, n, n_jobs);
    // rank 0 writes and reports; every rank exits with its code
    exit_code = ranks->root_only([&] { return write_and_report(*a, *ranks, *loaded, n, res); });
  });
}

}  // namespace uavsim::cli
