#include "vantage/Parallel.h"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "vantage/Error.h"

namespace vantage {

unsigned usableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallelFor(std::size_t count, int threads, const Termination& stop, ProgressReporter& progress,
                 const std::function<void(std::size_t)>& body) {
  const unsigned hw = usableCores();
  const std::size_t workers = std::min<std::size_t>(count, threads <= 0 ? hw : static_cast<unsigned>(threads));
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex errorMutex;
  // Every thread takes the next item; only the calling thread reports progress.
  auto run = [&](bool reporter) {
    for (;;) {
      if (failed.load() || stop()) {
        failed = true;
        return;
      }
      const std::size_t j = next.fetch_add(1);
      if (j >= count) return;
      try {
        body(j);
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      ++done;
      if (reporter) progress.advance(done.load());
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(run, false);
  run(true);
  for (auto& t : pool) t.join();
  progress.advance(done.load());
  if (error) std::rethrow_exception(error);
  if (stop() || done.load() < count) throw InterruptedError("the computation was stopped");
}

void bothAtOnce(const std::function<void()>& a, const std::function<void()>& b) {
  if (usableCores() < 2) {
    a();
    b();
    return;
  }
  std::exception_ptr second;
  std::thread other([&] {
    try {
      b();
    } catch (...) {
      second = std::current_exception();
    }
  });
  std::exception_ptr first;
  try {
    a();
  } catch (...) {
    first = std::current_exception();
  }
  other.join();
  if (first) std::rethrow_exception(first);
  if (second) std::rethrow_exception(second);
}

}  // namespace vantage
