// planner/ranges.h: per-UAV work handed out in ranges of indices, perhaps to several threads.
//
// A stage that loops over UAVs takes a RangeRunner and calls run_ranges(run, n, body): the
// simulator passes its worker pool's blocks (sim/stages.h block_runner), each UAV on the thread
// that owns it in every stage; a caller without threads passes nothing and the body runs here,
// whole. The planner's formation manager, the metrics and the Bullet world take one.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <type_traits>

namespace uavsim {

// body(b, e) for a range [b, e) of UAVs: a reference to a callable that outlives the call (a
// lambda passed straight to run_ranges), without std::function's allocation
class RangeBody {
 public:
  template <class F>
  requires(!std::is_same_v<std::decay_t<F>, RangeBody>)
      RangeBody(F&& f)  // NOLINT: implicit, as std::function's
      : ctx_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* c, std::size_t b, std::size_t e) {
          (*static_cast<std::remove_reference_t<F>*>(c))(b, e);
        }) {}
  void operator()(std::size_t b, std::size_t e) const { call_(ctx_, b, e); }

 private:
  void* ctx_;
  void (*call_)(void*, std::size_t, std::size_t);
};
// Runs body(b, e) over consecutive ranges that cover [0, n), each index once, perhaps on several
// threads at once (so the body writes only what belongs to its own indices); empty: body(0, n)
// here. The simulator passes its worker pool's blocks (sim/stages.h block_runner).
using RangeRunner = std::function<void(std::size_t n, const RangeBody& body)>;
inline void run_ranges(const RangeRunner& run, std::size_t n, const RangeBody& body) {
  if (run)
    run(n, body);
  else
    body(0, n);
}

}  // namespace uavsim
