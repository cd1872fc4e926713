// The one way the studies run work in parallel.
#ifndef MOBMAN_STUDIES_PARALLEL_H_
#define MOBMAN_STUDIES_PARALLEL_H_

#include <cstddef>
#include <functional>

namespace mobman {

/// Calls body(i) for every i in [0, count) on min(jobs, count) threads (the
/// calling thread among them), each index once, in increasing order of
/// start. Results must go to per-index slots: body runs concurrently with
/// itself. If a call throws, the others already running finish, no index
/// starts after it, and once every thread has stopped the exception of the
/// lowest index that threw is rethrown (the same one for any `jobs`, when
/// the same indices throw). Throws InputError if jobs < 1.
void ParallelFor(std::size_t count, int jobs, const std::function<void(std::size_t i)>& body);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_PARALLEL_H_
