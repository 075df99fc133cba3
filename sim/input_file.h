// sim/input_file.h: reading the files a user names (a scene, a heightmap, the files of a run
// directory, a plugin), one way everywhere.
//
// Only regular files are read. A FIFO would block the reader forever (and a signal could not
// end it cleanly), /dev/zero never ends, a directory has no bytes: each is refused by stat()
// before it is opened, then opened with O_NONBLOCK and checked again with fstat(), so a file
// swapped for a FIFO between the two checks is refused too rather than blocking. Messages say
// what the path is ("not a regular file (a FIFO)", "too many levels of symbolic links", the OS's
// reason), never just "no such file" when something is there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace uavsim {

// "" when `p` names a regular file (symlinks followed), else what is wrong, in lowercase:
// "no such file", "is a directory", "not a regular file (a FIFO)", "not a regular file (a
// character device)", "too many levels of symbolic links", "permission denied", ...
std::string input_file_problem(const std::filesystem::path& p);

// Throws InputError "P: <problem>" unless `p` is a regular file. `missing` replaces "no such
// file" when given (e.g. "no such scene file").
void require_regular_file(const std::filesystem::path& p, const std::string& missing = "");

// Reads a regular file whole. Throws InputError "P: <problem>" (see input_file_problem), or
// "P: is N bytes; at most M are accepted (<what>)" when it is larger than max_bytes: the size is
// known before anything is read, so an oversized file costs no memory.
std::string read_input_file(const std::filesystem::path& p, std::uintmax_t max_bytes,
                            const std::string& what = "", const std::string& missing = "");

// The first n bytes of a regular file (fewer when it is shorter), for headers read before the
// whole file; also sets *size_bytes to the file's size when given.
std::string read_input_prefix(const std::filesystem::path& p, std::size_t n,
                              std::uintmax_t* size_bytes = nullptr);

}  // namespace uavsim
