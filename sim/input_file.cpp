#include "sim/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "sim/errors.h"

namespace uavsim {

namespace fs = std::filesystem;

namespace {

std::string lower_first(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

// what stat()'s errno means for a file the user named
std::string errno_problem(int err) {
  switch (err) {
    case ENOENT:
      return "no such file";
    case ENOTDIR:
      return "no such file (a folder on its path is a file)";
    case ELOOP:
      return "too many levels of symbolic links";
    default:
      return lower_first(std::strerror(err));
  }
}

std::string mode_problem(mode_t m) {
  if (S_ISREG(m)) return "";
  if (S_ISDIR(m)) return "is a directory";
  if (S_ISFIFO(m)) return "not a regular file (a FIFO)";
  if (S_ISCHR(m)) return "not a regular file (a character device)";
  if (S_ISBLK(m)) return "not a regular file (a block device)";
  if (S_ISSOCK(m)) return "not a regular file (a socket)";
  return "not a regular file";
}

[[noreturn]] void refuse(const fs::path& p, const std::string& problem,
                         const std::string& missing) {
  const bool absent = problem == "no such file" && !missing.empty();
  throw InputError(p.string() + ": " + (absent ? missing : problem));
}

// an open descriptor of a regular file (see the header); *st describes it
int open_regular(const fs::path& p, struct stat* st, const std::string& missing) {
  if (::stat(p.c_str(), st) != 0) refuse(p, errno_problem(errno), missing);
  if (const std::string why = mode_problem(st->st_mode); !why.empty()) refuse(p, why, missing);
  // O_NONBLOCK: should p have become a FIFO since the stat, open() must not wait for a writer
  const int fd = ::open(p.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) refuse(p, errno_problem(errno), missing);
  if (::fstat(fd, st) != 0 || !S_ISREG(st->st_mode)) {
    const std::string why = S_ISREG(st->st_mode) ? errno_problem(errno) : mode_problem(st->st_mode);
    ::close(fd);
    refuse(p, why, missing);
  }
  return fd;
}

struct Fd {
  int fd;
  ~Fd() { ::close(fd); }
};

// reads until end of file or `limit` bytes, whichever comes first, growing `out` from `hint`
// bytes; false (errno set) on a read error
bool read_up_to(int fd, std::string& out, std::size_t limit, std::size_t hint) {
  out.resize(std::min(limit, std::max<std::size_t>(hint, 1)));
  std::size_t got = 0;
  while (got < limit) {
    if (got == out.size()) out.resize(std::min(limit, out.size() * 2));
    const ssize_t r = ::read(fd, out.data() + got, out.size() - got);
    if (r < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  out.resize(got);
  return true;
}

}  // namespace

std::string input_file_problem(const fs::path& p) {
  struct stat st;
  if (::stat(p.c_str(), &st) != 0) return errno_problem(errno);
  return mode_problem(st.st_mode);
}

void require_regular_file(const fs::path& p, const std::string& missing) {
  if (const std::string why = input_file_problem(p); !why.empty()) refuse(p, why, missing);
}

std::string read_input_file(const fs::path& p, std::uintmax_t max_bytes, const std::string& what,
                            const std::string& missing) {
  struct stat st;
  const Fd f{open_regular(p, &st, missing)};
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes)
    throw InputError(p.string() + ": is " + std::to_string(size) + " bytes; at most " +
                     std::to_string(max_bytes) + " are accepted" +
                     (what.empty() ? "" : " (" + what + ")"));
  std::string out;
  // to the end, or one byte past the cap when the file grew meanwhile
  if (!read_up_to(f.fd, out, static_cast<std::size_t>(max_bytes) + 1,
                  static_cast<std::size_t>(size) + 1))
    throw InputError(p.string() + ": read error: " + lower_first(std::strerror(errno)));
  if (out.size() > max_bytes)
    throw InputError(p.string() + ": grew past " + std::to_string(max_bytes) +
                     " bytes while being read");
  return out;
}

std::string read_input_prefix(const fs::path& p, std::size_t n, std::uintmax_t* size_bytes) {
  struct stat st;
  const Fd f{open_regular(p, &st, "")};
  if (size_bytes) *size_bytes = static_cast<std::uintmax_t>(st.st_size);
  std::string out;
  if (!read_up_to(f.fd, out, n, n))
    throw InputError(p.string() + ": read error: " + lower_first(std::strerror(errno)));
  return out;
}

}  // namespace uavsim
