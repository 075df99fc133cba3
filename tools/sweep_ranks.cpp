#include "tools/sweep_ranks.h"

#include <cstdlib>

#include "sim/errors.h"
#include "sim/parallel.h"

namespace uavsim::cli {

namespace {
SweepRanksFactory g_mpi = nullptr;
}  // namespace

int SweepRanks::default_jobs() const { return hardware_threads(); }

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

void set_mpi_sweep_ranks(SweepRanksFactory f) { g_mpi = f; }

std::unique_ptr<SweepRanks> make_sweep_ranks() {
  if (!launched_by_mpi()) return std::make_unique<SweepRanks>();
  if (!g_mpi)
    throw InputError(
        "sweep: started by an MPI launcher (mpirun, srun), but this program has no MPI support; "
        "run the uavsim executable (built with -DUAVSIM_MPI=ON)");
  return g_mpi();
}

}  // namespace uavsim::cli
