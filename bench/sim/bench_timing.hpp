// Helpers shared by the physics benchmarks (bench_scaling, bench_ode_peer, bench_setup): the process's CPU
// time, the median of repeated measurements (the upper middle one for an even count) and a strict parser
// for their integer arguments.
#pragma once
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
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

// TEXT as an integer in [lo, hi]; anything else (a flag it does not know, "10x", "-1") prints what was
// expected and the usage line, and exits with 2 before anything is measured.
inline int IntArg(const char* what, const char* text, long lo, long hi, const char* usage) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
    std::fprintf(stderr, "error: %s: expected an integer in [%ld, %ld], got '%s'\nusage: %s\n", what, lo, hi, text, usage);
    std::exit(2);
  }
  return static_cast<int>(v);
}

}  // namespace formsim::bench
