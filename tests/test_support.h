// tests/test_support.h: what every suite's tests share: a temporary directory of their own,
// whole-file reads and writes, a shell command's status and output, and the check that a call
// is refused as bad input.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sim/errors.h"

namespace uavsim::test {

// A fresh directory under the system's temp directory, unique to this object (mkdtemp: two
// suites, or two test runs on one machine, never share one), removed with everything in it
// when the object goes, a failed assertion included
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string t = (std::filesystem::temp_directory_path() / "uavsim-test-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
    path = t;
  }
  ~TempDir() {
    std::error_code ec;  // a test may have taken the write permission away
    std::filesystem::permissions(path, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& s) const { return path / s; }
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

struct CmdResult {
  int rc = -1;
  std::string out;  // stdout (and stderr when the command line merges it)
};

// runs a shell command line; out is its stdout, rc its exit status (-1: did not start or exit)
inline CmdResult run_shell(const std::string& cmd) {
  CmdResult r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// the same with stderr merged into out
inline CmdResult run_merged(const std::string& cmd) { return run_shell(cmd + " 2>&1"); }

// fn() must throw InputError (bad input), its message holding every needle
template <class Fn>
void expect_input_error(Fn fn, std::initializer_list<std::string> needles) {
  try {
    fn();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const auto& n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

}  // namespace uavsim::test
