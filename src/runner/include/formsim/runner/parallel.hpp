// Per-robot work on several threads: a oneTBB task_arena owned by the Simulation (the physics can run in
// the same arena). For(n, body) calls body(begin, end) on disjoint ranges covering [0, n) and returns when
// all are done. A body must only write the state of the indices it is given, so results do not depend on
// the thread count or the schedule: reductions are made afterwards, in id order, by the caller.
#pragma once
#include <cstddef>
#include <functional>
#include <memory>

namespace formsim::runner {

// A loop with less work than this in all [s] runs inline on the calling thread: handing it to a worker and
// joining costs more than the second thread saves. Measured (bench/swarm/swarm_bench.py, 2-vCPU AMD EPYC,
// quiet, 2026-12-22, each stage's 1-thread time against its 2-thread time): at N = 100, loops of about 3 us
// (actuate), 10 us (path errors), 26 us (one exchange round) and 45 us (health) of work ran 0.29, 0.36, 0.23
// and 0.70 times as fast on 2 threads; at N = 1000 a 100 us loop (path errors) ran 1.64 times as fast.
inline constexpr double kMinParallelWorkS = 50e-6;

class Parallel {
 public:
  // `threads` = 0: the cores available to this process (oneTBB's default concurrency). 1: everything runs
  // on the calling thread, without TBB.
  explicit Parallel(int threads = 0);
  ~Parallel();
  Parallel(const Parallel&) = delete;
  Parallel& operator=(const Parallel&) = delete;

  // Replaces the arena (not while a For or Execute is running).
  void SetThreads(int threads);
  int threads() const { return threads_; }
  // body(begin, end) over [0, n), in chunks of at least `grain` indices. `index_s`: about what one index
  // costs on one thread [s] (0: not known); when n * index_s < kMinParallelWorkS, body(0, n) runs inline.
  void For(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body, std::size_t grain = 8,
           double index_s = 0.0) const;
  // Runs `f` inside the arena (for a caller's own tbb algorithms, e.g. physics shards).
  void Execute(const std::function<void()>& f) const;

  // The cores available to this process.
  static int AvailableCores();

 private:
  struct Arena;
  int threads_;
  std::unique_ptr<Arena> arena_;
};

}  // namespace formsim::runner
