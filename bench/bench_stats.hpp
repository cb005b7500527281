#pragma once
/// \file bench_stats.hpp
/// What the benchmarks print of their timing samples.
#include <algorithm>
#include <vector>

namespace rnsim::bench {

/// The median of v (for an even count, the upper of the two middle values).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace rnsim::bench
