#include "sim/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "sim/errors.h"

namespace uavsim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTmpInfix = ".tmp-";

std::string os_reason(int err) {
  std::string s = std::strerror(err);
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

bool process_alive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// a temporary name beside `file`, unique per process and call: FILE.tmp-PID-N
fs::path temp_beside(const fs::path& file) {
  static std::atomic<unsigned long> counter{0};
  std::string t = file.string();
  t += kTmpInfix;
  t += std::to_string(::getpid());
  t += '-';
  t += std::to_string(counter++);
  return t;
}

// writes `bytes` to tmp (for `file`), or removes it and throws OutputError with the OS's reason
void write_temp(const fs::path& tmp, const fs::path& file, std::string_view bytes) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(os_reason(errno) + " writing " + file.string());
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int err = errno;
  if (ok && std::fflush(f) != 0) {
    ok = false;
    err = errno;
  }
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (!ok) {
    std::remove(tmp.c_str());
    throw OutputError(os_reason(err) + " writing " + file.string());
  }
}

}  // namespace

long temp_file_pid(const std::string& name, const std::string& file_name) {
  const std::string prefix = file_name + kTmpInfix;
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
  long pid = -1;
  const char* b = name.data() + prefix.size();
  const auto r = std::from_chars(b, name.data() + name.size(), pid);
  return r.ec == std::errc() && r.ptr != b && *r.ptr == '-' ? pid : -1;
}

void remove_stale_temp_files(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const std::string name = file.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = temp_file_pid(it->path().filename().string(), name);
    if (pid > 0 && pid != ::getpid() && !process_alive(pid)) fs::remove(it->path(), ec);
  }
}

void write_files_atomic(const std::vector<std::pair<fs::path, std::string_view>>& files) {
  std::vector<fs::path> tmps;
  try {
    for (const auto& [file, bytes] : files) {
      tmps.push_back(temp_beside(file));
      write_temp(tmps.back(), file, bytes);
    }
  } catch (...) {
    for (const auto& t : tmps) std::remove(t.c_str());
    throw;
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    if (::rename(tmps[k].c_str(), files[k].first.c_str()) != 0) {
      const int err = errno;
      for (std::size_t j = k; j < tmps.size(); ++j) std::remove(tmps[j].c_str());
      throw OutputError(os_reason(err) + " moving " + files[k].first.string() + " into place");
    }
  }
}

void write_file_atomic(const fs::path& file, std::string_view bytes) {
  const fs::path tmp = temp_beside(file);
  write_temp(tmp, file, bytes);
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw OutputError(os_reason(err) + " moving " + file.string() + " into place");
  }
}

}  // namespace uavsim
