// tools/sweep_ranks.h: who runs which runs of `uavsim sweep`: this process alone, or one rank of
// an MPI job (`mpirun -n P uavsim sweep ...`, `srun -n P uavsim sweep ...`).
//
// The sweep command talks to this interface only. The plain implementation here runs everything
// in-process. The MPI one (tools/mpi_sweep.cpp) is linked into a second executable alone,
// uavsim-mpi (built beside uavsim), whose main() installs it with install_mpi_sweep();
// make_sweep_ranks() picks it only when an MPI launcher started the process. The uavsim
// executable, the Python module and the test binaries carry no MPI: a plain run never loads an
// MPI library, so it runs on a machine without one. Under a launcher, `uavsim sweep` exec()s
// uavsim-mpi with the same arguments (same pid and environment, so the launcher's rank
// bookkeeping and MPI_Init work as if it had started uavsim-mpi itself).
#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "sim/sweep.h"

namespace uavsim::cli {

class SweepRanks {
 public:
  virtual ~SweepRanks() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  bool root() const { return rank() == 0; }
  // the runs are spread over processes (an interrupted sweep then keeps nothing)
  virtual bool distributed() const { return false; }
  // default --jobs: the hardware threads shared by the ranks on this machine
  virtual int default_jobs() const;

  // Runs the input checks on every rank. True when they passed everywhere. When they threw on
  // any rank, every rank stops before any run: a rank whose error the root did not also report
  // rethrows it (so it is printed once, by rank 0, when every rank saw the same), the others
  // return false (exit 2).
  virtual bool agree(const std::function<void()>& checks) {
    checks();
    return true;
  }

  // The sweep, each rank taking its share (run k on rank k mod P). On the root the whole result
  // (every rank's runs, by index); elsewhere this rank's share. Interrupted on every rank when it
  // was on any; then the runs are dropped everywhere (nothing is gathered).
  // on_run sees each of this rank's runs as it finishes.
  virtual SweepResult run(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                          const std::atomic<bool>* stop, const SweepProgressFn& progress,
                          int threads, const SweepRunFn& on_run = {}) {
    return run_sweep(base, runs, sweep_seed, jobs, stop, progress, threads, on_run);
  }

  // fn (writing files, printing) on the root alone; its exit code on every rank. An exception on
  // the root is rethrown there after the other ranks were told (they return 1, or 2 for bad
  // input).
  virtual int root_only(const std::function<int()>& fn) { return fn(); }
};

// true when an MPI launcher started this process: OMPI_COMM_WORLD_SIZE (Open MPI's mpirun),
// PMI_SIZE (MPICH, Intel MPI, Slurm's PMI-2) or PMIX_RANK (PMIx: srun --mpi=pmix, Open MPI 5)
bool launched_by_mpi();

// the ranks of this process: the installed MPI implementation under an MPI launcher, else the
// plain one. InputError under a launcher when this build has no MPI.
std::unique_ptr<SweepRanks> make_sweep_ranks();

// In the uavsim executable: when an MPI launcher started this process for the sweep command,
// replaces it with uavsim-mpi from this executable's folder (same arguments). Returns when not
// launched by MPI, for other commands, or when there is no uavsim-mpi (make_sweep_ranks then
// refuses the launch with a message).
void exec_mpi_sibling_if_launched(int argc, char** argv);

using SweepRanksFactory = std::unique_ptr<SweepRanks> (*)();
void set_mpi_sweep_ranks(SweepRanksFactory f);
// tools/mpi_sweep.cpp: installs the MPI implementation (uavsim-mpi's main() calls it)
void install_mpi_sweep();

}  // namespace uavsim::cli
