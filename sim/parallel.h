// sim/parallel.h: work split over threads so that the result never depends on the split.
//
//   parallel_for   independent jobs (checks, sweep variants) on a few short-lived threads
//   WorkerPool     the tick's persistent workers: one call hands out items to every thread
//
// In both, each item writes only its own result slot, and anything combined across items is
// combined afterwards in a fixed (index) order, so any thread count gives the same bytes.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <new>
#include <thread>
#include <type_traits>
#include <vector>

namespace uavsim {

// Calls body(k) for k = 0 .. n-1, each index once, on min(jobs, n) threads (on the calling
// thread alone when that is 1); each thread takes the next unclaimed index. When a call returns
// false (interrupted), no thread starts another index.
template <class Body>
void parallel_for(std::size_t n, int jobs, Body&& body) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> halt{false};
  auto worker = [&] {
    while (!halt.load()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= n) return;
      if (!body(k)) halt = true;
    }
  };
  const std::size_t threads = std::max<std::size_t>(1, std::min<std::size_t>(std::max(jobs, 1), n));
  if (threads == 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

// Asks for the cache lines of [p, p + bytes) in a state this core may write them in (x86's
// prefetchw; a read prefetch elsewhere), and goes on: a hint, no effect on any value. A pass on
// the threads that writes each UAV's entries (a held path, the next state) into lines the other
// core has read since they were last written (a teammate's path in its decisions, a state in
// its detect pass) otherwise waits at each store for that core to let go of its copy, one line
// at a time between long chains of arithmetic; asked for a few UAVs ahead, the waits overlap.
// (0F 0D /1 is a no-op on x86-64 CPUs without the instruction.)
inline void prefetch_for_write(const void* p, std::size_t bytes) {
  const char* c = static_cast<const char*>(p);
  const std::uintptr_t first = reinterpret_cast<std::uintptr_t>(c) & ~std::uintptr_t{63};
  const std::uintptr_t last = reinterpret_cast<std::uintptr_t>(c + bytes - 1);
  for (std::uintptr_t a = first; a <= last; a += 64) {
#if defined(__x86_64__)
    asm volatile("prefetchw %0" ::"m"(*reinterpret_cast<const char*>(a)));
#else
    __builtin_prefetch(reinterpret_cast<const void*>(a), 1);
#endif
  }
}

// The number of hardware threads (at least 1).
inline int hardware_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Persistent workers for the tick loop. run(n, fn) calls fn(begin, end, worker) over chunks of
// [0, n) on the calling thread (worker 0) and the pool's threads (1 .. threads-1), and returns
// when every item is done. Small jobs run on the calling thread alone. An exception thrown by fn
// is rethrown by run() after every thread has stopped. Not reentrant.
class WorkerPool {
 public:
  explicit WorkerPool(int threads)
      : threads_(std::max(threads, 1)),
        blocks_(static_cast<std::size_t>(threads_)),
        slots_(static_cast<std::size_t>(threads_)) {
    for (int w = 1; w < threads_; ++w) pool_.emplace_back([this, w] { loop(w); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      hand_.quit = true;
      hand_.generation.fetch_add(1);
    }
    cv_.notify_all();
    for (auto& t : pool_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return threads_; }

  // chunk: items handed out at a time; below min_parallel items it all runs on the caller
  template <class Fn>
  void run(std::size_t n, Fn&& fn, std::size_t chunk = 64, std::size_t min_parallel = 128) {
    start(n, fn, chunk, min_parallel, false);
  }
  // The same, each thread starting on one contiguous block, thread w the w-th, a chunk at a
  // time: every stage run so puts the same items on the same thread, and their data stays in
  // that core's cache (on this machine a UAV's data written on one core cost about twice as
  // much to touch on the other). A thread done with its own block takes half of what is left of
  // another's at a time (from where its owner has got to), so a core that runs slower for a
  // while, or a block of costlier items, does not hold up the stage: only the tail moves.
  template <class Fn>
  void run_blocks(std::size_t n, Fn&& fn, std::size_t min_parallel = 128, std::size_t chunk = 8) {
    start(n, fn, chunk, min_parallel, true);
  }

  // run_blocks with a value for each thread to gather its items into: fn(b, e, acc) adds items
  // [b, e) to acc, its thread's own (on a cache line of its own, starting as `init`, fold's
  // identity; every chunk a thread takes adds to the same one). Returns the threads' values
  // folded in thread order, fold(fold(init, acc_0), acc_1) ... Which thread takes which items
  // depends on timing, so the result is the same for any split only when fold is associative
  // and commutative (a maximum, a minimum, an or, an integer sum), as every caller's is.
  template <class T, class Fn, class Fold>
  T reduce_blocks(std::size_t n, const T& init, Fn&& fn, Fold&& fold,
                  std::size_t min_parallel = 128, std::size_t chunk = 8) {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= sizeof(Slot) &&
                  alignof(T) <= alignof(Slot));
    for (Slot& sl : slots_) ::new (static_cast<void*>(sl.bytes)) T(init);
    auto body = [&](std::size_t b, std::size_t e, int w) {
      fn(b, e, *std::launder(reinterpret_cast<T*>(slots_[static_cast<std::size_t>(w)].bytes)));
    };
    start(n, body, chunk, min_parallel, true);
    T r = init;
    for (Slot& sl : slots_) r = fold(r, *std::launder(reinterpret_cast<T*>(sl.bytes)));
    return r;
  }

 private:
  template <class Fn>
  void start(std::size_t n, Fn& fn, std::size_t chunk, std::size_t min_parallel, bool blocks) {
    if (n == 0) return;
    if (threads_ == 1 || n < min_parallel) {
      fn(std::size_t{0}, n, 0);
      return;
    }
    using F = std::remove_reference_t<Fn>;
    // Everything a worker reads to start is on one line (hand_), written here and published by
    // the generation's increment, whose ordering covers the relaxed stores before it: no store
    // here waits for the other core's copy of its line to be given up, and a worker takes the
    // whole job in one transfer. (Before, four seq_cst stores and a job across two lines, one
    // shared with the mutex, cost a handover about 2.3 us here against 1.0 for the work.)
    Job& job = hand_.job;
    job.ctx = const_cast<void*>(static_cast<const void*>(&fn));
    job.call = [](void* ctx, std::size_t b, std::size_t e, int w) {
      (*static_cast<F*>(ctx))(b, e, w);
    };
    job.n = n;
    job.chunk = std::max<std::size_t>(chunk, 1);
    job.blocks = blocks;
    if (blocks) {
      const auto t = static_cast<std::size_t>(threads_);
      for (std::size_t k = 0; k < t; ++k) {
        blocks_[k].next.store(n * k / t, std::memory_order_relaxed);
        blocks_[k].end = n * (k + 1) / t;
      }
    } else {
      next_.value.store(0, std::memory_order_relaxed);
    }
    error_ = nullptr;
    // the workers add to done_ (never reset: each job waits for threads_ - 1 more)
    const std::size_t target = done_seen_ + static_cast<std::size_t>(threads_ - 1);
    done_seen_ = target;
    {
      std::lock_guard<std::mutex> lock(mu_);  // no waiter misses the change (it checks under mu_)
      hand_.generation.fetch_add(1);
    }
    cv_.notify_all();
    work(0);
    // wait for the others (they are already running: spin, then yield)
    for (int spin = 0; done_.value.load(std::memory_order_acquire) != target; ++spin) relax(spin);
    if (error_) std::rethrow_exception(error_);
  }

  struct Job {
    void* ctx = nullptr;
    void (*call)(void*, std::size_t, std::size_t, int) = nullptr;
    std::size_t n = 0, chunk = 1;
    bool blocks = false;  // run_blocks: a block a thread to start on, by its index
  };

  // the job over [b, e) on worker w; false when it threw (the first error is kept for run())
  bool call(std::size_t b, std::size_t e, int w) {
    try {
      hand_.job.call(hand_.job.ctx, b, e, w);
      return true;
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mu_);
      if (!error_) error_ = std::current_exception();
      return false;
    }
  }

  void work(int w) {
    if (hand_.job.blocks) {
      // its own block first, a chunk at a time; then the others' in turn, half of what is left
      // of one at a time: its owner claims its chunks on that counter too, and each claim from
      // the other core moves the counter's line between the two (a round trip of 146-387 ns
      // here), so chunk by chunk the two would spend the end of every stage handing it back
      // and forth (8 us of a 10 us stage of cheap items)
      const auto t = static_cast<std::size_t>(threads_);
      for (std::size_t i = 0; i < t; ++i) {
        Block& k = blocks_[(static_cast<std::size_t>(w) + i) % t];
        while (true) {
          std::size_t take = hand_.job.chunk;
          if (i > 0) {
            const std::size_t now = k.next.load(std::memory_order_relaxed);
            if (now >= k.end) break;
            take = std::max(take, (k.end - now) / 2);
          }
          const std::size_t b = k.next.fetch_add(take);
          if (b >= k.end) break;
          if (!call(b, std::min(k.end, b + take), w)) {  // stop handing out
            for (Block& x : blocks_) x.next.store(x.end);
            return;
          }
        }
      }
      return;
    }
    while (true) {
      const std::size_t b = next_.value.fetch_add(hand_.job.chunk);
      if (b >= hand_.job.n) return;
      if (!call(b, std::min(hand_.job.n, b + hand_.job.chunk), w))
        next_.value.store(hand_.job.n);  // stop handing out
    }
  }

  void loop(int w) {
    unsigned long seen = 0;
    while (true) {
      // spin briefly before sleeping: a tick hands out work several times in a row
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
      for (int spin = 0;
           hand_.generation.load() == seen && std::chrono::steady_clock::now() < until; ++spin)
        relax(spin);
      if (hand_.generation.load() == seen) {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return hand_.generation.load() != seen; });
      }
      seen = hand_.generation.load();
      if (hand_.quit) return;
      work(w);
      done_.value.fetch_add(1, std::memory_order_release);
    }
  }

  // a wait's step: the CPU's pause for the first spins (a sched_yield costs about a microsecond
  // here, longer than a handover between two cores), then yield to whatever else wants the CPU
  static void relax(int spin) {
#if defined(__x86_64__) || defined(__i386__)
    if (spin < 4096) {
      __builtin_ia32_pause();
      return;
    }
#endif
    (void)spin;
    std::this_thread::yield();
  }

  // read-only once constructed (the workers read threads_ and the two vectors' data)
  int threads_;
  std::vector<std::thread> pool_;
  // the job handed out, its generation (a worker spins on it) and the stop flag: one line,
  // written only by the calling thread
  struct alignas(64) Handout {
    std::atomic<unsigned long> generation{0};
    Job job;
    bool quit = false;  // written under mu_ before the generation's increment
  };
  static_assert(sizeof(Handout) == 64);
  Handout hand_;
  // run_blocks: each thread's block, the next item to hand out and its end (a cache line each)
  struct alignas(64) Block {
    std::atomic<std::size_t> next{0};
    std::size_t end = 0;
  };
  std::vector<Block> blocks_;
  // reduce_blocks: each thread's value
  struct alignas(64) Slot {
    alignas(64) unsigned char bytes[64];
  };
  std::vector<Slot> slots_;
  // a counter on a line of its own
  struct alignas(64) Counter {
    std::atomic<std::size_t> value{0};
  };
  Counter next_;  // run(): the next item to hand out
  Counter done_;  // jobs finished by the workers, ever; done_seen_ is the count start() awaits
  std::size_t done_seen_ = 0;
  // the calling thread's (the workers take them only to sleep, or to keep an error)
  alignas(64) std::mutex mu_;
  std::condition_variable cv_;
  std::mutex error_mu_;
  std::exception_ptr error_;
};

}  // namespace uavsim
