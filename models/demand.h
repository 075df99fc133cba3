// models/demand.h: the two tiers of internal checks (Drake's DRAKE_DEMAND / DRAKE_ASSERT).
//
//   UAVSIM_DEMAND(cond)  always on: a documented precondition or an invariant whose failure means
//                        a bug in uavsim or in code calling it (never bad user input: that is an
//                        InputError with a message naming the file and key). On failure it
//                        prints the condition and file:line to stderr and aborts.
//   UAVSIM_ASSERT(cond)  the same, compiled only in debug builds (NDEBUG unset): for checks on hot
//                        paths that a release build should not pay for.
#pragma once

namespace uavsim::internal {

// prints "uavsim: internal error: demand failed: COND at FILE:LINE" and aborts
[[noreturn]] void demand_failed(const char* condition, const char* file, int line);

}  // namespace uavsim::internal

#define UAVSIM_DEMAND(condition)                                           \
  do {                                                                     \
    if (!(condition))                                                      \
      ::uavsim::internal::demand_failed(#condition, __FILE__, __LINE__);   \
  } while (false)

#ifdef NDEBUG
#define UAVSIM_ASSERT(condition) \
  do {                           \
  } while (false)
#else
#define UAVSIM_ASSERT(condition) UAVSIM_DEMAND(condition)
#endif
