#include "sim/runner.h"

#include "sim/recorder.h"

namespace uavsim {

namespace {

SimOptions sim_options(const RunOptions& o, TickObserver* own) {
  SimOptions so;
  so.controller = o.controller;
  so.threads = o.threads;
  so.time_stages = o.time_stages;
  if (own) so.observers.push_back(own);
  so.observers.insert(so.observers.end(), o.observers.begin(), o.observers.end());
  return so;
}

}  // namespace

Metrics run_headless(const Scene& scene, const RunOptions& opts) {
  Simulator sim(std::make_shared<const Scene>(scene), sim_options(opts, nullptr));
  return sim.run(opts.stop, opts.progress);
}

RunDirResult run_to_dir(const Scene& scene, const std::filesystem::path& dir,
                        const RunOptions& opts, const RunWriter::Options& writer) {
  RunRecorder rec(dir, writer);  // refuses a bad DIR before anything runs
  Simulator sim(std::make_shared<const Scene>(scene), sim_options(opts, &rec));
  RunDirResult r;
  r.metrics = sim.run(opts.stop, opts.progress);
  r.timer = sim.state().timer;
  r.removed = rec.commit(scene, r.metrics);
  return r;
}

}  // namespace uavsim
