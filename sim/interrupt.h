// sim/interrupt.h: how long work is stopped from outside (SIGINT, SIGTERM in the CLI).
//
// Two ways, one for each kind of phase:
//   - loops that poll: the tick loop, the renderer's frame loop, sweeps and checks take a
//     `const std::atomic<bool>* stop` and end at the next tick, frame or run, committing what
//     they have as a complete set;
//   - phases that neither poll nor write anything (reading and parsing a scene or a run
//     directory, decoding a heightmap, building the world or the renderer's scene, packing a
//     view page) mark themselves with an AbortablePhase. A signal handler that finds one open
//     may end the process at once (_exit), since nothing is half-written then.
// The library never installs handlers; tools/cli_common.cpp does.
#pragma once

#include <atomic>

namespace uavsim {

namespace detail {
// how many AbortablePhase objects are open, in any thread (lock-free: read by signal handlers)
inline std::atomic<int> g_abortable_phases{0};
}  // namespace detail

class AbortablePhase {
 public:
  AbortablePhase() { detail::g_abortable_phases.fetch_add(1); }
  ~AbortablePhase() { detail::g_abortable_phases.fetch_sub(1); }
  AbortablePhase(const AbortablePhase&) = delete;
  AbortablePhase& operator=(const AbortablePhase&) = delete;
};

// true while an AbortablePhase is open in any thread (async-signal-safe)
inline bool in_abortable_phase() { return detail::g_abortable_phases.load() > 0; }

}  // namespace uavsim
