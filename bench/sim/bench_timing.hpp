// Timing helpers shared by the physics benchmarks (bench_scaling, bench_ode_peer): the process's CPU time
// and the median of repeated measurements (the upper middle one for an even count).
#pragma once
#include <time.h>

#include <algorithm>
#include <vector>

namespace formsim::bench {

inline double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace formsim::bench
