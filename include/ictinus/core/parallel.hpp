// ictinus/core/parallel.hpp: the preprocesses' one way to spread independent
// work items over threads (clusters, charts).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace ictinus {

// The threads an option asks for: `requested`, or every core for 0 (the SDK's
// one rule for `threads = 0`). At least 1.
inline int worker_threads(int requested) {
  return requested > 0 ? requested : std::max(1, int(std::thread::hardware_concurrency()));
}

// Runs body(i) for every i in [0, count) on `threads` threads (the caller's is
// one of them); items are handed out one at a time, so uneven items balance.
// body must be safe to call concurrently for different i.
template <typename Body>
void parallel_for(std::size_t count, int threads, Body&& body) {
  const std::size_t workers = std::min<std::size_t>(std::size_t(std::max(threads, 1)), count);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < count; i = next++) body(i);
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

}  // namespace ictinus
