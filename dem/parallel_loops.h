// Loops over particles, contacts or bonds that run on all OpenMP threads only when there is
// enough work to share.
//
// Entering an OpenMP parallel region costs a futex wake-up even for a team of one thread: about
// 1.1 µs on the 2-core VM (docs/performance.md, "The price of an empty parallel region"), more
// than a 155-grain step's whole integration loop. An `if` clause does not avoid it (the region is
// still entered with one thread), so small loops and one-thread runs take a plain loop instead.
#pragma once

#include <cstddef>
#include <memory>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace demfe::dem {

// Below this many items a loop runs on one thread: starting a parallel region costs more than
// the work it would share.
constexpr std::size_t kParallelThreshold = 4096;

// True when a loop over n items runs on several threads.
inline bool share_among_threads(std::size_t n) {
#ifdef _OPENMP
  return n > kParallelThreshold && omp_get_max_threads() > 1;
#else
  (void)n;
  return false;
#endif
}

// body(i) for i = 0 .. n-1; each i must touch only its own data.
template <class Body>
void for_each_index(std::size_t n, const Body& body) {
  if (!share_among_threads(n)) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) body(i);
}

// combine(...combine(combine(identity, body(0)), body(1))..., body(n-1)) on one thread; on
// several, each thread combines its static block in index order and the blocks are combined in
// thread order, so that a run on a given thread count gives the same result every time.
template <class T, class Body, class Combine>
T reduce_indices(std::size_t n, T identity, const Body& body, const Combine& combine) {
  T total = identity;
  if (!share_among_threads(n)) {
    for (std::size_t i = 0; i < n; ++i) total = combine(total, body(i));
    return total;
  }
#ifdef _OPENMP
  // One plain array element per thread (not std::vector<bool>, whose elements share words).
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  std::unique_ptr<T[]> block(new T[threads]);
  for (std::size_t t = 0; t < threads; ++t) block[t] = identity;
#pragma omp parallel
  {
    T local = identity;
#pragma omp for schedule(static) nowait
    for (std::size_t i = 0; i < n; ++i) local = combine(local, body(i));
    block[static_cast<std::size_t>(omp_get_thread_num())] = local;
  }
  for (std::size_t t = 0; t < threads; ++t) total = combine(total, block[t]);
#endif
  return total;
}

}  // namespace demfe::dem
