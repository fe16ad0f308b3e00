// A minimal parallel loop for independent work items (eyes, pairs,
// candidate poses): items i = 0 .. count-1 are dealt round-robin to
// `threads` workers, so the assignment, and hence any per-item result, is
// deterministic. fn(i) must only write to item i's own output.
#ifndef OMMA_MODEL_PARALLEL_H_
#define OMMA_MODEL_PARALLEL_H_

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace omma {

// Runs fn(i) for every i; rethrows the first exception after all workers
// have stopped.
template <typename Fn>
void ParallelFor(size_t count, int threads, const Fn& fn) {
  const size_t workers = std::max<size_t>(
      1, std::min<size_t>(count, static_cast<size_t>(std::max(1, threads))));
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&](size_t first) {
    try {
      for (size_t i = first; i < count; i += workers) fn(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (size_t w = 0; w < workers; ++w) pool.emplace_back(work, w);
    for (std::thread& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

// Worker count for "use the machine": hardware_concurrency, at least 1.
inline int HardwareThreads() {
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace omma

#endif  // OMMA_MODEL_PARALLEL_H_
