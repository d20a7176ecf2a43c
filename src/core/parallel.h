// A parallel loop over independent items, shared by the recognizer and the detector.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace evorec {

/// fn(i) for i in [0, n) on up to `threads` threads (0 = all cores). Each i runs on one thread
/// and should write only its own result, so results do not depend on the thread count. The
/// first exception is rethrown after every thread has ended (no further items start).
template <typename Fn>
void ParallelFor(size_t n, int threads, const Fn& fn) {
  const size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t t = std::min(n, threads > 0 ? size_t(threads) : cores);
  if (t <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t k = 1; k < t; ++k) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace evorec
