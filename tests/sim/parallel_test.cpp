// sim/parallel.h: the tick's worker pool hands out every item exactly once, in either mode;
// run_blocks starts thread w on the w-th contiguous block, in chunks, and a thread done with its
// own takes the rest of another's, half of what is left at a time; reduce_blocks folds what
// each thread gathered; errors reach the caller.
#include "sim/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace uavsim {
namespace {

TEST(WorkerPool, EveryItemOnceInBothModes) {
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    for (std::size_t n : {0ul, 1ul, 127ul, 128ul, 1000ul, 4099ul}) {
      std::vector<int> seen(n, 0);
      pool.run(n, [&](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) ++seen[i];
      }, 7, 16);
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << threads << " " << n << " " << i;
      std::vector<int> seen2(n, 0);
      pool.run_blocks(n, [&](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) ++seen2[i];
      }, 16);
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen2[i], 1) << threads << " " << n << " " << i;
    }
  }
}

TEST(WorkerPool, BlocksAreHandedOutInChunksFromEachThreadsOwn) {
  const int threads = 3;
  WorkerPool pool(threads);
  const std::size_t n = 1000, chunk = 8;
  const auto t = static_cast<std::size_t>(threads);
  struct Call {
    std::size_t b, e;
    int w;
  };
  for (int call = 0; call < 20; ++call) {
    std::vector<int> owner(n, -1);
    std::vector<Call> calls;
    std::mutex mu;
    pool.run_blocks(n, [&](std::size_t b, std::size_t e, int w) {
      {
        std::lock_guard<std::mutex> lock(mu);
        calls.push_back({b, e, w});
      }
      for (std::size_t i = b; i < e; ++i) owner[i] = w;
    }, 128, chunk);
    for (std::size_t i = 0; i < n; ++i) ASSERT_GE(owner[i], 0) << i;
    // the calls cover [0, n) once, each within one block [n k / T, n (k + 1) / T): its owner's
    // a chunk at most, another thread's at most half the block (half of what was left of it)
    std::sort(calls.begin(), calls.end(), [](const Call& x, const Call& y) { return x.b < y.b; });
    std::size_t at = 0;
    for (const Call& c : calls) {
      EXPECT_EQ(c.b, at);
      ASSERT_GT(c.e, c.b);
      at = c.e;
      std::size_t k = 0;
      while (c.b >= n * (k + 1) / t) ++k;
      const std::size_t start = n * k / t, end = n * (k + 1) / t;
      EXPECT_LE(c.e, end) << c.b;
      if (c.w == static_cast<int>(k))
        EXPECT_LE(c.e - c.b, chunk) << c.b;
      else
        EXPECT_LE(c.e - c.b, std::max(chunk, (end - start) / 2)) << c.b;
    }
    EXPECT_EQ(at, n);
  }
  // below min_parallel: all on the caller
  std::vector<int> owner(100, -1);
  pool.run_blocks(100, [&](std::size_t b, std::size_t e, int w) {
    for (std::size_t i = b; i < e; ++i) owner[i] = w;
  });
  for (int w : owner) EXPECT_EQ(w, 0);
}

// a thread held up in its first chunk does not hold up its block: the caller, done with its
// own, takes every other chunk of it (the held thread waits until it has, or gives up after
// 10 s, when the count below fails)
TEST(WorkerPool, AThreadDoneWithItsBlockTakesTheRestOfAnother) {
  WorkerPool pool(2);
  const std::size_t n = 1000, chunk = 8;  // thread 1's block: [500, 1000)
  std::vector<int> owner(n, -1);
  std::atomic<int> taken{0};  // items of thread 1's block that thread 0 ran
  std::atomic<bool> first{true};
  pool.run_blocks(n, [&](std::size_t b, std::size_t e, int w) {
    if (w == 1 && first.exchange(false)) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (taken.load() < 500 - static_cast<int>(chunk) && std::chrono::steady_clock::now() < until)
        std::this_thread::yield();
    }
    for (std::size_t i = b; i < e; ++i) {
      owner[i] = w;
      if (w == 0 && i >= 500) ++taken;
    }
  }, 128, chunk);
  EXPECT_GE(taken.load(), 500 - static_cast<int>(chunk));
  for (std::size_t i = 0; i < n; ++i) EXPECT_GE(owner[i], 0) << i;
}

// every item gathered once into its thread's value, and the values folded: an integer sum and
// count (exact in any order) at every thread count, below min_parallel too, and after a run
// that threw (each value starts again from init)
TEST(WorkerPool, ReduceBlocksFoldsEveryItemOnce) {
  struct Tally {
    long sum, count;
  };
  auto add = [](Tally x, const Tally& y) { return Tally{x.sum + y.sum, x.count + y.count}; };
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    for (std::size_t n : {0ul, 1ul, 100ul, 128ul, 1000ul, 4099ul}) {
      for (int round = 0; round < 3; ++round) {
        const Tally t = pool.reduce_blocks(
            n, Tally{0, 0},
            [](std::size_t b, std::size_t e, Tally& acc) {
              for (std::size_t i = b; i < e; ++i) {
                acc.sum += static_cast<long>(i);
                ++acc.count;
              }
            },
            add, 128, 8);
        const long ln = static_cast<long>(n);
        EXPECT_EQ(t.count, ln) << threads << " " << n;
        EXPECT_EQ(t.sum, ln * (ln - 1) / 2) << threads << " " << n;
      }
    }
    EXPECT_THROW(pool.reduce_blocks(
                     1000, Tally{0, 0},
                     [](std::size_t b, std::size_t e, Tally& acc) {
                       acc.count += static_cast<long>(e - b);
                       if (b <= 999 && 999 < e) throw std::runtime_error("item");
                     },
                     add),
                 std::runtime_error);
    // a maximum with its index, in doubles: the largest item's, whichever thread took it
    struct Best {
      double v;
      long i;
    };
    const Best best = pool.reduce_blocks(
        5000, Best{-1.0, -1},
        [](std::size_t b, std::size_t e, Best& acc) {
          for (std::size_t i = b; i < e; ++i) {
            const double v = static_cast<double>((i * 7919) % 5000);
            if (v > acc.v) acc = {v, static_cast<long>(i)};
          }
        },
        [](Best x, const Best& y) { return y.v > x.v ? y : x; });
    EXPECT_EQ(best.v, 4999.0);
    EXPECT_EQ((best.i * 7919) % 5000, 4999);
  }
}

// Handover after handover (the job and its generation on one line, done_ counting up and never
// reset): thousands of small jobs in a row in both modes, some after the workers have gone to
// sleep (over 200 us idle), each done whole before its call returns and never touched by a
// thread after it, and the pool destroyed with its workers asleep
TEST(WorkerPool, ThousandsOfHandoversInARowEachDoneWholeBeforeItReturns) {
  for (int threads : {2, 3}) {
    WorkerPool pool(threads);
    std::vector<int> seen(300, 0);
    std::atomic<int> late{0};
    for (int job = 0; job < 6000; ++job) {
      const std::size_t n = 130 + static_cast<std::size_t>(job % 170);
      std::atomic<bool> returned{false};
      auto body = [&](std::size_t b, std::size_t e, int) {
        if (returned.load()) ++late;
        for (std::size_t i = b; i < e; ++i) ++seen[i];
      };
      if (job % 2) {
        pool.run_blocks(n, body, 128, 1 + static_cast<std::size_t>(job % 9));
      } else {
        pool.run(n, body, 1 + static_cast<std::size_t>(job % 13), 128);
      }
      returned = true;
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(seen[i], 1) << threads << " job " << job << " item " << i;
      std::fill(seen.begin(), seen.end(), 0);
      if (job % 1000 == 999) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // asleep
    }
    EXPECT_EQ(late.load(), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

TEST(WorkerPool, AnErrorInAnyBlockReachesTheCaller) {
  WorkerPool pool(2);
  for (std::size_t bad : {0ul, 999ul}) {  // in the caller's block, and in the other thread's
    EXPECT_THROW(pool.run_blocks(1000, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t i = b; i < e; ++i)
        if (i == bad) throw std::runtime_error("item");
    }), std::runtime_error);
  }
  // the pool still works afterwards
  std::vector<int> seen(500, 0);
  pool.run_blocks(500, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) ++seen[i];
  });
  for (int v : seen) EXPECT_EQ(v, 1);
}

}  // namespace
}  // namespace uavsim
