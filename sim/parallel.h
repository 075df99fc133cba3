// sim/parallel.h: independent jobs on a few threads, for checks and sweeps. Each job writes only
// its own result slot, so the outcome does not depend on the number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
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

}  // namespace uavsim
