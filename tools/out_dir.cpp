// tools/out_dir.cpp: an output directory made ready before any run starts (sweep, study).
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "tools/commands.h"

namespace uavsim::cli {

namespace fs = std::filesystem;

bool prepare_out_dir(const std::string& flag, const fs::path& dir) {
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(flag + " " + dir.string() + ": exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(flag + " " + dir.string() + ": cannot be created: " + ec.message());
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(flag + " " + dir.string() + ": is not writable");
  return !existed;
}

}  // namespace uavsim::cli
