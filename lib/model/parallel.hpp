// Deterministic parallel work: `lanes` independent pieces, run on up to `threads` threads.
// Callers give each lane its own output and combine them in lane order, so results do not
// depend on the number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

namespace saferoute::model {

// 0 means all hardware threads.
inline int resolve_threads(int threads) {
  return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

inline void run_lanes(std::size_t lanes, int threads,
                      const std::function<void(std::size_t)>& lane) {
  const std::size_t workers =
      std::min<std::size_t>(lanes, static_cast<std::size_t>(resolve_threads(threads)));
  if (workers <= 1) {
    for (std::size_t l = 0; l < lanes; ++l) lane(l);
    return;
  }
  // Lanes are handed out one at a time, so that a long lane (a long recording, a large
  // subject) does not leave the other threads idle behind a fixed share.
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t l = next++; l < lanes; l = next++) lane(l);
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

}  // namespace saferoute::model
