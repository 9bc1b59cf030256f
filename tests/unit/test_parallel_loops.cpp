// The loops of dem/parallel_loops.h: serial below the threshold or on one thread (no OpenMP
// region entered at all), shared among threads above it, with the serial loop's results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/parallel_loops.h"

using namespace demfe::dem;

namespace {
// Sets the OpenMP thread count for the scope (the unit tests run with OMP_NUM_THREADS=1).
struct ThreadCount {
  explicit ThreadCount(int n) {
#ifdef _OPENMP
    saved = omp_get_max_threads();
    omp_set_num_threads(n);
#else
    (void)n;
#endif
  }
  ~ThreadCount() {
#ifdef _OPENMP
    omp_set_num_threads(saved);
#endif
  }
  int saved = 1;
};

bool in_parallel_region() {
#ifdef _OPENMP
  return omp_in_parallel() != 0;
#else
  return false;
#endif
}
}  // namespace

TEST(ParallelLoops, SmallLoopsAndOneThreadEnterNoParallelRegion) {
  // The point of the helpers: a region costs a futex call even for one thread.
  for (const auto& [threads, n] : {std::pair<int, std::size_t>{2, kParallelThreshold}, {1, 4 * kParallelThreshold}}) {
    ThreadCount tc(threads);
    EXPECT_FALSE(share_among_threads(n));
    int inside = 0;
    for_each_index(n, [&](std::size_t) { inside += in_parallel_region(); });
    EXPECT_EQ(inside, 0) << threads << " threads, " << n << " items";
    EXPECT_EQ(reduce_indices(n, 0, [](std::size_t) { return static_cast<int>(in_parallel_region()); },
                             std::plus<int>()),
              0);
  }
}

#ifdef _OPENMP
TEST(ParallelLoops, LargeLoopsOnTwoThreadsGiveTheSerialResults) {
  const std::size_t n = 3 * kParallelThreshold + 17;  // not a multiple of the thread count
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(0.37 * static_cast<double>(i));
  const auto value = [&](std::size_t i) { return x[i]; };
  const auto max_of = [](double a, double b) { return std::max(a, b); };
  const auto negative = [&](std::size_t i) { return x[i] < -0.9999; };
  const auto either = [](bool a, bool b) { return a || b; };
  double serial_sum = 0.0, serial_max = -1e300;
  bool serial_any = false;
  for (std::size_t i = 0; i < n; ++i) {
    serial_sum += x[i];
    serial_max = std::max(serial_max, x[i]);
    serial_any = serial_any || negative(i);
  }
  ThreadCount tc(2);
  ASSERT_TRUE(share_among_threads(n));
  std::vector<int> regions(n, 0);
  for_each_index(n, [&](std::size_t i) { regions[i] = in_parallel_region(); });
  EXPECT_EQ(std::count(regions.begin(), regions.end(), 1), static_cast<long>(n));  // every item, once, shared
  // The maximum and the flag are exact in any order; the sum is the same on every call (blocks
  // combined in thread order) and differs from the serial sum by round-off only: n terms of
  // magnitude <= 1 give at most n eps.
  EXPECT_EQ(reduce_indices(n, -1e300, value, max_of), serial_max);
  EXPECT_EQ(reduce_indices(n, false, negative, either), serial_any);
  const double sum = reduce_indices(n, 0.0, value, std::plus<double>());
  EXPECT_EQ(reduce_indices(n, 0.0, value, std::plus<double>()), sum);
  EXPECT_NEAR(sum, serial_sum, static_cast<double>(n) * 2.3e-16);
}
#endif
