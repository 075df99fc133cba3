// sim/atomic_file.h: whole-file writes that never leave a partial file behind.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace uavsim {

// Writes `bytes` to a temporary name beside `file` (FILE.tmp-PID-N: unique per process and call,
// so concurrent writers never share one), then renames it into place. On any failure the
// temporary is removed and OutputError says the OS's reason and names `file` ("no space left on
// device writing out/sweep.json"); `file` is then as it was.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

// Several files as a set: every one is written to its temporary first; only when all are
// written are they renamed into place (in the order given). A failure before the renames removes
// the temporaries and leaves every file as it was.
void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string_view>>& files);

// Removes FILE.tmp-PID-N beside `file` left by processes that no longer exist (killed with
// SIGKILL mid-write); a live process's temporaries are left alone.
void remove_stale_temp_files(const std::filesystem::path& file);

// the PID in `name` when it is `file_name`.tmp-PID-N, else -1
long temp_file_pid(const std::string& name, const std::string& file_name);

}  // namespace uavsim
