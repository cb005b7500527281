#pragma once
/// \file bench_stats.hpp
/// What the benchmarks print of their timing samples.
#include <time.h>

#include <algorithm>
#include <vector>

namespace rnsim::bench {

/// The median of v (for an even count, the upper of the two middle values).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// This thread's CPU time, ms: what other processes on a shared core take is not counted.
inline double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

}  // namespace rnsim::bench
