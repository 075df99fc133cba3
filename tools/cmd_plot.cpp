// tools/cmd_plot.cpp: `uavsim plot RUN [...]`: the paper's figures from a run directory. The
// same code as tools/plot: Debian's /usr/bin/python3 runs tools/plot.py from the source tree this
// uavsim was built from (its path is compiled in), with every argument passed through, and its
// exit code is uavsim's.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "sim/input_file.h"
#include "tools/commands.h"

namespace uavsim::cli {

namespace {
constexpr const char* kPython = "/usr/bin/python3";
}

void add_plot_command(CLI::App& app, int&) {
  auto* cmd = app.add_subcommand(
      "plot",
      "the paper's figures from a run directory (tools/plot.py; `uavsim plot --help` for its "
      "flags)");
  // everything goes to plot.py, --help included
  cmd->prefix_command();
  cmd->set_help_flag();
  cmd->allow_extras();
  cmd->callback([cmd] {
    const std::string script = UAVSIM_PLOT_SCRIPT;
    if (const std::string why = input_file_problem(script); !why.empty())
      throw InputError("plot: " + script + " (the plot tool of the source tree uavsim was built "
                       "from): " + why);
    if (::access(kPython, X_OK) != 0)
      throw InputError(std::string("plot: ") + kPython + " is missing: tools/setup-deps installs "
                       "Debian's python3 with numpy and matplotlib");
    std::vector<std::string> args = {kPython, script};
    for (const std::string& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    std::fflush(stderr);
    ::execv(kPython, argv.data());
    // only reached when exec failed
    throw OutputError(std::string("plot: cannot run ") + kPython + ": " + std::strerror(errno));
  });
}

}  // namespace uavsim::cli
