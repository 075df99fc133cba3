#include "tools/sweep_ranks.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string_view>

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

void exec_mpi_sibling_if_launched(int argc, char** argv) {
  if (!launched_by_mpi()) return;
  // the subcommand: the first argument that is not an option (uavsim has no global options
  // taking values)
  int cmd = 1;
  while (cmd < argc && argv[cmd][0] == '-') ++cmd;
  if (cmd >= argc || std::string_view(argv[cmd]) != "sweep") return;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return;
  const std::filesystem::path sibling = self.parent_path() / "uavsim-mpi";
  if (!std::filesystem::exists(sibling, ec)) return;  // make_sweep_ranks says why
  ::execv(sibling.c_str(), argv);
  // exec failed: say so, and let make_sweep_ranks refuse the launch
  std::fprintf(stderr, "uavsim: cannot start %s: %s\n", sibling.c_str(), std::strerror(errno));
}

void set_mpi_sweep_ranks(SweepRanksFactory f) { g_mpi = f; }

std::unique_ptr<SweepRanks> make_sweep_ranks() {
  if (!launched_by_mpi()) return std::make_unique<SweepRanks>();
  if (!g_mpi)
    throw InputError(
        "sweep: started by an MPI launcher (mpirun, srun), but there is no uavsim-mpi beside this "
        "program to run the ranks (build with -DUAVSIM_MPI=ON, which needs libopenmpi-dev: "
        "tools/setup-deps)");
  return g_mpi();
}

}  // namespace uavsim::cli
