#include "models/demand.h"

#include <cstdio>
#include <cstdlib>

namespace uavsim::internal {

void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "uavsim: internal error: demand failed: %s at %s:%d\n", condition, file,
               line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace uavsim::internal
