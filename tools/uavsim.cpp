// tools/uavsim.cpp: the uavsim command line; built twice: `uavsim` (no MPI) and, with
// -DUAVSIM_MPI=ON, `uavsim-mpi` (the same commands, `sweep` spread over MPI ranks). Under an MPI
// launcher `uavsim sweep` replaces itself with its sibling uavsim-mpi (tools/sweep_ranks.h), so
// `mpirun -n P uavsim sweep ...` works while a plain `uavsim` needs no MPI library at all.
#include <cstdio>
#include <exception>

#include "tools/commands.h"
#include "tools/sweep_ranks.h"

int main(int argc, char** argv) {
  using namespace uavsim;
  CLI::App app{
      "uavsim: fixed-wing UAV formation flight simulator (direction-restricted kinematics, "
      "lead plane - wingman formations, priority avoidance, APF planner)"};
  app.require_subcommand(1);
  int exit_code = 0;
  cli::add_run_command(app, exit_code);
  cli::add_render_command(app, exit_code);
  cli::add_check_command(app, exit_code);
  cli::add_sweep_command(app, exit_code);
  cli::add_study_command(app, exit_code);
  cli::add_controllers_command(app, exit_code);
  cli::add_view_command(app, exit_code);
#ifdef UAVSIM_MPI_BINARY
  cli::install_mpi_sweep();  // used only under mpirun / srun
#else
  cli::exec_mpi_sibling_if_launched(argc, argv);  // returns unless it exec'd uavsim-mpi
#endif
  cli::install_signal_handlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints usage errors itself; bad flags are bad input: exit 2 (help: 0)
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "uavsim: error: %s\n", e.what());
    return 2;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "uavsim: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uavsim: internal error: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
