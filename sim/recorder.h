// sim/recorder.h: observers that turn a run into its outputs. The formats themselves live in
// sim/run_format.h; these only take what the tick loop shows them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/run_format.h"
#include "sim/sim.h"

namespace uavsim {

// one tick of SimState as trajectory rows
void fill_samples(const SimState& s, std::vector<TrajectorySample>& out);

// Writes DIR/trajectory.csv, events.jsonl, metrics.json and run_scene.json through a RunWriter:
// staged while the run goes, committed as a set by commit().
class RunRecorder : public TickObserver {
 public:
  // Checks DIR and opens the staging folder. Throws InputError when DIR is a file, cannot be
  // written, or holds something that is not a run (unless opts.force); nothing is left behind.
  // Records every opts.record_every-th tick (the last one always); opts.trajectory chooses CSV,
  // HDF5 or no trajectory file.
  explicit RunRecorder(const std::filesystem::path& dir, const RunWriter::Options& opts = {});

  void on_tick(const Scene& scene, const SimState& s) override;
  void on_event(const Event& e) override;

  // Flushes everything and moves the set into place. Returns the earlier run's derived outputs
  // that were removed (frames/, plots/, ...).
  std::vector<std::string> commit(const Scene& scene, Metrics& m);

 private:
  RunWriter writer_;
  int every_;
  bool trajectory_;  // a trajectory file is written (not --trajectory none)
  std::vector<std::string> ids_;
  std::vector<TrajectorySample> rows_;
  // the last tick shown but not recorded (every_ > 1), recorded at commit
  double pending_t_s_ = 0;
  bool pending_ = false;
};

// Records a run into memory, as load_run would read its directory back (the Python bindings'
// render(), tests). Every tick it is shown, or every `every`-th.
class MemoryRecorder : public TickObserver {
 public:
  explicit MemoryRecorder(const Scene& scene, int every = 1);
  void on_tick(const Scene& scene, const SimState& s) override;
  void on_event(const Event& e) override;
  // the run so far (collision episodes indexed from the events)
  const RunData& run();

 private:
  RunData run_;
  int every_;
  std::int64_t seen_ = 0;
  std::vector<TrajectorySample> rows_;
  bool dirty_ = true;
};

}  // namespace uavsim
