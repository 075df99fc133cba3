#include "sim/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <system_error>

namespace uavsim {

namespace {

std::atomic<unsigned long> g_counter{0};

// a temporary name beside `file`, unique per process and call
std::filesystem::path temp_beside(const std::filesystem::path& file) {
  std::string t = file.string();
  t += ".tmp-";
  t += std::to_string(::getpid());
  t += '-';
  t += std::to_string(g_counter++);
  return t;
}

// writes `bytes` to tmp, or removes it and throws
void write_temp(const std::filesystem::path& tmp, std::string_view bytes) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(tmp.string() + ": cannot create file");
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(tmp.string() + ": write failed");
  }
}

}  // namespace

void write_files_atomic(
    const std::vector<std::pair<std::filesystem::path, std::string_view>>& files) {
  std::vector<std::filesystem::path> tmps;
  try {
    for (const auto& [file, bytes] : files) {
      tmps.push_back(temp_beside(file));
      write_temp(tmps.back(), bytes);
    }
  } catch (...) {
    for (const auto& t : tmps) std::remove(t.c_str());
    throw;
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    std::error_code ec;
    std::filesystem::rename(tmps[k], files[k].first, ec);
    if (ec) {
      for (std::size_t j = k; j < tmps.size(); ++j) std::remove(tmps[j].c_str());
      throw std::runtime_error(files[k].first.string() + ": rename failed: " + ec.message());
    }
  }
}

void write_file_atomic(const std::filesystem::path& file, std::string_view bytes) {
  const std::filesystem::path tmp = temp_beside(file);
  write_temp(tmp, bytes);
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(file.string() + ": rename failed: " + ec.message());
  }
}

}  // namespace uavsim
