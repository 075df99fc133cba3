// sim/runner.h: whole runs, the way the command line, sweeps, checks and the Python bindings do
// them, so each does not wire a Simulator and its recorders by hand.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/metrics.h"
#include "sim/run_format.h"
#include "sim/scene.h"
#include "sim/sim.h"

namespace uavsim {

struct RunOptions {
  std::shared_ptr<Controller> controller;  // null: the scene's
  std::vector<TickObserver*> observers;    // besides the recorder
  const std::atomic<bool>* stop = nullptr;
  ProgressFn progress;
  int threads = 0;  // the tick's worker threads (0: every hardware thread)
  bool time_stages = false;  // SimOptions::time_stages (run_to_dir returns the timer)
};

// Runs a scene with no files written: metrics and the trajectory hash (tests, sweeps, bench).
Metrics run_headless(const Scene& scene, const RunOptions& opts = {});
inline Metrics run_headless(const Scene& scene, const std::atomic<bool>* stop) {
  RunOptions o;
  o.stop = stop;
  return run_headless(scene, o);
}

struct RunDirResult {
  Metrics metrics;
  std::vector<std::string> removed;  // an earlier run's derived outputs removed from DIR
  StageTimer timer;                  // wall time per stage, when RunOptions::time_stages
};

// Runs a scene into DIR (trajectory.csv, events.jsonl, metrics.json, run_scene.json), committed
// as a set when the run ends (completed, interrupted or stopped by a numerical fault). Throws
// InputError before anything runs when DIR is unusable, and InputError (nothing written) when a
// controller returns an invalid command.
RunDirResult run_to_dir(const Scene& scene, const std::filesystem::path& dir,
                        const RunOptions& opts = {}, const RunWriter::Options& writer = {});

}  // namespace uavsim
