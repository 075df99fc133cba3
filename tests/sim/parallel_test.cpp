// sim/parallel.h: the tick's worker pool hands out every item exactly once, in either mode;
// run_blocks gives thread w the w-th contiguous block, every call alike; errors reach the caller.
#include "sim/parallel.h"

#include <gtest/gtest.h>

#include <stdexcept>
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

TEST(WorkerPool, BlocksAreContiguousAndTheSameThreadsEveryCall) {
  const int threads = 3;
  WorkerPool pool(threads);
  const std::size_t n = 1000;
  std::vector<int> first(n, -1);
  for (int call = 0; call < 20; ++call) {
    std::vector<int> owner(n, -1);
    std::vector<int> calls(threads, 0);
    pool.run_blocks(n, [&](std::size_t b, std::size_t e, int w) {
      ++calls[static_cast<std::size_t>(w)];
      for (std::size_t i = b; i < e; ++i) owner[i] = w;
    });
    // one block a thread, thread w the w-th: [n w / T, n (w + 1) / T)
    for (int w = 0; w < threads; ++w) EXPECT_EQ(calls[static_cast<std::size_t>(w)], 1);
    for (std::size_t i = 0; i < n; ++i) {
      const int w = owner[i];
      ASSERT_GE(w, 0);
      const auto uw = static_cast<std::size_t>(w), t = static_cast<std::size_t>(threads);
      EXPECT_GE(i, n * uw / t);
      EXPECT_LT(i, n * (uw + 1) / t);
    }
    if (call == 0) first = owner;
    EXPECT_EQ(owner, first) << "call " << call;
  }
  // below min_parallel: all on the caller
  std::vector<int> owner(100, -1);
  pool.run_blocks(100, [&](std::size_t b, std::size_t e, int w) {
    for (std::size_t i = b; i < e; ++i) owner[i] = w;
  });
  for (int w : owner) EXPECT_EQ(w, 0);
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
