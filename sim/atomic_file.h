// sim/atomic_file.h: whole-file writes that never leave a partial file behind.
#pragma once

#include <filesystem>
#include <string_view>
#include <utility>
#include <vector>

namespace uavsim {

// Writes `bytes` to a temporary name beside `file` (unique per process and call, so concurrent
// writers never share one), then renames it into place. On any failure the temporary is removed
// and std::runtime_error names the file.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

// Several files as a set: every one is written to its temporary first; only when all are
// written are they renamed into place (in the order given). A failure before the renames removes
// the temporaries and leaves every file as it was.
void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string_view>>& files);

}  // namespace uavsim
