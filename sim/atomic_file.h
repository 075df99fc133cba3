// sim/atomic_file.h: whole-file writes that never leave a partial file behind.
#pragma once

#include <filesystem>
#include <string_view>

namespace uavsim {

// Writes `bytes` to a temporary name beside `file` (unique per process and call, so concurrent
// writers never share one), then renames it into place. On any failure the temporary is removed
// and std::runtime_error names the file.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

}  // namespace uavsim
