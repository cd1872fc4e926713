#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "mobman/model/errors.h"

namespace mobman {

void ParallelFor(std::size_t count, int jobs, const std::function<void(std::size_t i)>& body) {
  if (jobs < 1) throw InputError("jobs = " + std::to_string(jobs) + ", expected >= 1");
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::vector<std::exception_ptr> errors(count);
  auto worker = [&] {
    for (std::size_t i; !stop && (i = next++) < count;) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
        stop = true;
      }
    }
  };
  const std::size_t threads = std::min(count, static_cast<std::size_t>(jobs));
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace mobman
