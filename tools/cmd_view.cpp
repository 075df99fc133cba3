// tools/cmd_view.cpp: `uavsim view RUN [--out FILE]`: one self-contained HTML replay of a run
// (tools/view_pack.h packs it; tools/viewer is the page).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "sim/atomic_file.h"
#include "sim/interrupt.h"
#include "sim/run_format.h"
#include "tools/commands.h"
#include "tools/view_pack.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

fs::path write_view(const fs::path& run_dir, const ViewOptions& opts, const fs::path& out,
                    bool quiet) {
  std::optional<RunData> run;
  std::optional<ViewPage> page;
  {
    const AbortablePhase packing;  // reading and packing write nothing: a signal may end it
    run.emplace(load_run(run_dir));
    page.emplace(pack_view(*run, opts));
  }
  const fs::path file = out.empty() ? run_dir / "view.html" : out;
  remove_stale_temp_files(file);
  write_file_atomic(file, page->html);
  if (!quiet)
    std::fprintf(stderr, "view: %s (%.1f MB, %zu of %zu ticks, %s)\n", file.c_str(),
                 static_cast<double>(page->html.size()) / 1e6, page->samples, run->tick_count(),
                 page->every == 1 ? "every tick"
                                  : ("every " + std::to_string(page->every) + " ticks").c_str());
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
  cmd->add_flag("-q,--quiet", *quiet, "no summary line (default: off)");
  cmd->callback([=, &exit_code] {
    validate_view_options(*opts);
    const fs::path file = out->empty() ? fs::path(*run) / "view.html" : fs::path(*out);
    // the place to write before the run is read (without --out: the run directory's view.html)
    if (!out->empty())
      check_output_file("--out", file);
    else if (fs::is_directory(*run))
      check_output_file("view", file);
    const fs::path written = write_view(*run, *opts, file, *quiet);
    std::printf("view       %s\n", written.c_str());
    exit_code = 0;
  });
}

}  // namespace uavsim::cli
