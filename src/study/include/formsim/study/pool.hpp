// A local process pool: up to N child processes at a time (posix_spawn), each with its stdout and stderr in
// a log file. A child that fails does not stop the others; a stop request (SIGINT/SIGTERM seen by the
// caller) sends SIGTERM to every running child, waits for them (SIGKILL after a grace period) and starts
// nothing more. No threads: one loop reaps children with waitpid.
#pragma once
#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace formsim::study {

struct PoolJob {
  std::vector<std::string> argv;  // argv[0] is the program path (not searched in PATH)
  std::string log_path;           // stdout and stderr go here (truncated)
};

struct PoolResult {
  bool started = false;   // false: not started (the pool was stopped first) or could not be spawned
  int exit_code = -1;     // the child's exit status, or 128 + signal if a signal killed it
  double wall_time_s = 0;
  std::string spawn_error;  // set if posix_spawn failed
};

struct PoolOptions {
  int jobs = 1;                               // children at a time (>= 1)
  const std::atomic<bool>* stop = nullptr;    // polled; true = stop starting, terminate the running ones
  std::chrono::milliseconds poll{20};         // how often the loop looks for finished children
  std::chrono::seconds kill_grace{10};        // SIGTERM to SIGKILL
  // Called after each job ends, with its index and result, and about once a second (index -1) for a redraw.
  std::function<void(int index, const PoolResult& result)> on_event;
};

// Runs `jobs` in order, at most opt.jobs at a time; returns one result per job (same order).
std::vector<PoolResult> RunPool(const std::vector<PoolJob>& jobs, const PoolOptions& opt);

// The number of processors this process may use (sched_getaffinity), at least 1.
int AvailableCores();

}  // namespace formsim::study
