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

void write_file_atomic(const fs::path& file, std::string_view bytes) {
  static std::atomic<unsigned long> counter{0};
  const fs::path tmp = file.string() + kTmpInfix + std::to_string(::getpid()) + "-" +
                       std::to_string(counter++);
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
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    err = errno;
    std::remove(tmp.c_str());
    throw OutputError(os_reason(err) + " moving " + file.string() + " into place");
  }
}

}  // namespace uavsim
