// sim/errors.h: the errors that reach a user (Drake's third tier: thrown errors). Internal
// preconditions are checked with UAVSIM_DEMAND (models/demand.h) instead.
#pragma once

#include <stdexcept>

namespace uavsim {

// Bad user input: a scene file, a flag, a heightmap, a run directory, or a controller's command.
// what() is one line naming the file (or flag, or UAV and tick), the key path and what would be
// valid. Command-line tools print it after "uavsim: error: " and exit with code 2; the Python
// bindings raise it as ValueError. Nothing has been written when it is thrown.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output could not be written (full disk, a file system gone read-only): what() is one line
// naming the path the user gave and the OS's reason. The CLI prints it after "uavsim: error: " and
// exits with code 1; the previous outputs in that place are left as they were.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace uavsim
