// The local process pool (pool.hpp): posix_spawn, a waitpid loop, SIGTERM then SIGKILL on a stop request.
#include "formsim/study/pool.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <thread>

extern char** environ;

namespace formsim::study {
namespace {

using Clock = std::chrono::steady_clock;

struct Running {
  std::size_t index;
  Clock::time_point start;
};

int ExitCodeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// Starts one child with stdin from /dev/null and stdout + stderr into its log; returns its pid or -1.
pid_t Spawn(const PoolJob& job, std::string& error) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, job.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  // The child gets default SIGINT/SIGTERM handling even if the caller ignores them, and an empty mask.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigemptyset(&empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  std::vector<std::string> args = job.argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args.front().c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    error = "cannot start " + args.front() + ": " + std::strerror(rc);
    return -1;
  }
  return pid;
}

// Terminates every running child: SIGTERM (formsim run then marks its run "interrupted"), SIGKILL after
// the grace period.
using Notify = std::function<void(int, const PoolResult&)>;

void StopAll(std::map<pid_t, Running>& running, std::vector<PoolResult>& results, const PoolOptions& opt,
             const Notify& notify) {
  for (const auto& [pid, r] : running) kill(pid, SIGTERM);
  const auto deadline = Clock::now() + opt.kill_grace;
  bool killed = false;
  while (!running.empty()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      auto it = running.find(pid);
      if (it == running.end()) continue;
      PoolResult& res = results[it->second.index];
      res.exit_code = ExitCodeOf(status);
      res.wall_time_s = std::chrono::duration<double>(Clock::now() - it->second.start).count();
      notify(static_cast<int>(it->second.index), res);
      running.erase(it);
      continue;
    }
    if (pid < 0 && errno == ECHILD) break;
    if (!killed && Clock::now() > deadline) {
      for (const auto& [p, r] : running) kill(p, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(opt.poll);
  }
}

}  // namespace

int AvailableCores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::vector<PoolResult> RunPool(const std::vector<PoolJob>& jobs, const PoolOptions& opt) {
  std::vector<PoolResult> results(jobs.size());
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  const int width = std::max(1, opt.jobs);
  auto last_tick = Clock::now();
  // A callback that throws (the caller cannot record a result: a full disk) stops the pool like a stop
  // request - every running child is terminated and waited for, none is left orphaned - and its exception
  // is thrown from RunPool once they are all gone.
  std::exception_ptr error;
  const Notify notify = [&](int index, const PoolResult& res) {
    if (!opt.on_event) return;
    try {
      opt.on_event(index, res);
    } catch (...) {
      if (!error) error = std::current_exception();
    }
  };
  auto stopping = [&] { return error || (opt.stop && opt.stop->load()); };
  while (next < jobs.size() || !running.empty()) {
    if (stopping()) {
      StopAll(running, results, opt, notify);
      break;
    }
    while (next < jobs.size() && static_cast<int>(running.size()) < width && !stopping()) {
      PoolResult& res = results[next];
      const pid_t pid = Spawn(jobs[next], res.spawn_error);
      res.started = pid > 0;
      if (pid > 0) {
        running.emplace(pid, Running{next, Clock::now()});
      } else {
        notify(static_cast<int>(next), res);
      }
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      auto it = running.find(pid);
      if (it == running.end()) continue;  // not one of ours
      PoolResult& res = results[it->second.index];
      res.exit_code = ExitCodeOf(status);
      res.wall_time_s = std::chrono::duration<double>(Clock::now() - it->second.start).count();
      const std::size_t index = it->second.index;
      running.erase(it);
      notify(static_cast<int>(index), res);
      continue;
    }
    std::this_thread::sleep_for(opt.poll);
    if (Clock::now() - last_tick > std::chrono::seconds(1)) {
      last_tick = Clock::now();
      notify(-1, PoolResult{});
    }
  }
  if (error) std::rethrow_exception(error);
  return results;
}

}  // namespace formsim::study
