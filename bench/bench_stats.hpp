#pragma once
/// \file bench_stats.hpp
/// What the benchmarks print of their timing samples.
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

/// Pins the calling thread to one CPU; exits 2, naming `program`, when it cannot (the benchmarks
/// of two threads run under taskset -c 0,1).
inline void pinThreadTo(int cpu, const char* program) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (pthread_setaffinity_np(pthread_self(), sizeof(set), &set) != 0) {
    std::fprintf(stderr, "%s: cannot pin a thread to CPU %d (run with taskset -c 0,1)\n", program, cpu);
    std::exit(2);
  }
}

/// Prints "load average after: 1 5 15" (min, /proc/loadavg; -1 when unreadable).
inline void printLoadAverage() {
  double l[3] = {-1, -1, -1};
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &l[0], &l[1], &l[2]) != 3) l[0] = -1;
    std::fclose(f);
  }
  std::printf("load average after: %.2f %.2f %.2f\n", l[0], l[1], l[2]);
}

}  // namespace rnsim::bench
