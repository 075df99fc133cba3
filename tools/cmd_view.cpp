// tools/cmd_view.cpp: `uavsim view RUN [--out FILE]`: one self-contained HTML replay of a run
// (tools/view_pack.h packs it; tools/viewer is the page).
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "sim/atomic_file.h"
#include "sim/run_format.h"
#include "tools/commands.h"
#include "tools/view_pack.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

void check_output_file(const std::string& flag, const fs::path& file) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw InputError(flag + " " + file.string() + ": is a directory");
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(flag + " " + file.string() + ": folder " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    throw InputError(flag + " " + file.string() + ": folder " + parent.string() +
                     " is not writable");
}

fs::path write_view(const fs::path& run_dir, const ViewOptions& opts, const fs::path& out,
                    bool quiet) {
  const RunData run = load_run(run_dir);
  const ViewPage page = pack_view(run, opts);
  const fs::path file = out.empty() ? run_dir / "view.html" : out;
  write_file_atomic(file, page.html);
  if (!quiet)
    std::fprintf(stderr, "view: %s (%.1f MB, %zu of %zu ticks, %s)\n", file.c_str(),
                 static_cast<double>(page.html.size()) / 1e6, page.samples, run.tick_count(),
                 page.every == 1 ? "every tick" : ("every " + std::to_string(page.every) + " ticks").c_str());
  return file;
}

void add_view_options(CLI::App& cmd, ViewOptions& o) {
  cmd.add_option("--every", o.every,
                 "keep every k-th recorded tick (and the last); default: as --max-mb allows");
  cmd.add_option("--max-mb", o.max_mb, "size budget of the page's data, MB")->capture_default_str();
}

void add_view_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "view", "write one self-contained HTML file replaying a run in 3-D (opens offline)");
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto opts = std::make_shared<ViewOptions>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("run", *run, "run directory (uavsim run --out DIR)")->required();
  cmd->add_option("--out", *out, "HTML file to write (default: RUN/view.html)");
  add_view_options(*cmd, *opts);
  cmd->add_flag("-q,--quiet", *quiet, "no summary line");
  cmd->callback([=, &exit_code] {
    validate_view_options(*opts);
    const fs::path file = out->empty() ? fs::path(*run) / "view.html" : fs::path(*out);
    if (!out->empty()) check_output_file("--out", file);
    const fs::path written = write_view(*run, *opts, file, *quiet);
    std::printf("view       %s\n", written.c_str());
    exit_code = 0;
  });
}

}  // namespace uavsim::cli
