// tools/uavsim.cpp: the uavsim command line; built twice: `uavsim` (no MPI) and, with
// -DUAVSIM_MPI=ON, `uavsim-mpi` (the same commands, `sweep` spread over MPI ranks). Under an MPI
// launcher `uavsim sweep` replaces itself with its sibling uavsim-mpi (tools/sweep_ranks.h), so
// `mpirun -n P uavsim sweep ...` works while a plain `uavsim` needs no MPI library at all.
//
// Exit codes: 0 done (and, for check and sweep, everything passed); 1 a check or sweep failed, a
// run hit a numerical fault, an output could not be written (a full disk: OutputError), or this
// CPU lacks the instructions the build was compiled for (sim/cpu_check.h); 2 bad
// input (a scene, a flag, a heightmap, a run directory, an output place: InputError, and
// CLI11's own usage errors); 130 interrupted (SIGINT, SIGTERM).
#include <cstdio>
#include <exception>
#include <string>

#include "sim/cpu_check.h"
#include "tools/commands.h"
#include "tools/sweep_ranks.h"

int main(int argc, char** argv) {
  using namespace uavsim;
  // a build for AVX2 copied to a CPU without it: say so, before anything uses it
  if (const std::string e = cpu_mismatch(); !e.empty()) {
    std::fprintf(stderr, "uavsim: error: %s\n", e.c_str());
    return 1;
  }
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
  cli::add_plot_command(app, exit_code);
  cli::install_signal_handlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version: CLI11 prints them, exit 0
    if (e.get_exit_code() == 0) return app.exit(e);
    // usage errors are bad input like any other: one line, our prefix, exit 2
    std::string where = "uavsim";
    for (const CLI::App* sub : app.get_subcommands()) where += " " + sub->get_name();
    std::fprintf(stderr, "uavsim: error: %s (see `%s --help`)\n", e.what(), where.c_str());
    return 2;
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
  // a signal that came while the last steps ran (the commit, a summary): still an interruption
  if (cli::interrupted().load()) return 130;
  return exit_code;
}
