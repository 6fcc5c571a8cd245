// formsim sweep SWEEP.yaml --out DIR [--jobs N] [--emit parallel|slurm]: expands a sweep file into one world
// per run (validated before anything runs), then runs every run not yet complete as a child `formsim run`
// in a local process pool, or writes the job files for GNU parallel or a Slurm job array.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "command.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/runner/controller_registry.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim/study/emit.hpp"
#include "formsim/study/pool.hpp"
#include "formsim/study/sweep.hpp"
#include "formsim/study/sweep_dir.hpp"
#include "progress.hpp"

namespace formsim::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_sweep_stop{false};
std::atomic<int> g_sweep_signal{0};
void OnSweepSignal(int sig) {
  g_sweep_signal.store(sig);
  g_sweep_stop.store(true);
}

// SIGINT and SIGTERM stop the pool (which terminates its children); the old handlers come back after.
class SweepSignals {
 public:
  SweepSignals() {
    struct sigaction sa {};
    sa.sa_handler = OnSweepSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &int_);
    sigaction(SIGTERM, &sa, &term_);
  }
  ~SweepSignals() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }
  SweepSignals(const SweepSignals&) = delete;
  SweepSignals& operator=(const SweepSignals&) = delete;

 private:
  struct sigaction int_ {}, term_ {};
};

struct SweepArgs {
  std::string sweep, out, emit = "none", progress = "auto", formsim_bin;
  int jobs = 0;
  bool dry_run = false;
  study::SlurmEmit slurm;
};

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("formsim") : p.string();
}

Progress::Mode SweepProgressMode(const std::string& name) {
  return name == "bar" ? Progress::Mode::kBar : name == "lines" ? Progress::Mode::kLines
         : name == "off" ? Progress::Mode::kQuiet : Progress::Mode::kAuto;
}

// The last line of a run's log that mentions an error (else its last line): the failure's message.
std::string LastErrorLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.find("error") != std::string::npos) last_error = line;
  }
  return last_error.empty() ? last : last_error;
}

// One line for the whole sweep: runs done of total, failures, ETA; redrawn on a terminal, else a log line
// every 10 % of the runs.
class SweepProgress {
 public:
  SweepProgress(std::size_t total, Progress::Mode mode) : total_(total), start_(Clock::now()) {
    tty_ = mode == Progress::Mode::kBar || (mode == Progress::Mode::kAuto && isatty(fileno(stderr)));
    quiet_ = mode == Progress::Mode::kQuiet;
  }
  void Finished(bool failed) {
    ++done_;
    if (failed) ++failed_;
    Draw(false);
  }
  void Tick() { Draw(false); }
  void Finish() { Draw(true); }

 private:
  void Draw(bool final) {
    if (quiet_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double eta = done_ > 0 ? elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_) : NAN;
    char line[200];
    std::snprintf(line, sizeof line, "sweep: %zu/%zu runs, %zu failed, %s elapsed, ETA %s", done_, total_, failed_,
                  FormatDuration(elapsed).c_str(), done_ == total_ ? "0 s" : FormatDuration(eta).c_str());
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s%s", line, final ? "\n" : "");
      std::fflush(stderr);
      return;
    }
    const std::size_t decile = total_ ? 10 * done_ / total_ : 10;
    if (final || decile > last_decile_) {
      last_decile_ = decile;
      formsim::Logger()->info("{}", line);
    }
  }
  std::size_t total_, done_ = 0, failed_ = 0, last_decile_ = 0;
  Clock::time_point start_;
  bool tty_ = false, quiet_ = false;
};

int Emit(const SweepArgs& a, const study::SweepSpec& spec, const study::SweepDir& sd, const std::vector<std::string>& todo) {
  if (a.emit == "parallel") {
    const fs::path script = study::EmitParallel(sd, todo, {a.jobs});
    formsim::Logger()->info("GNU parallel: {} jobs in {}; run: bash {} [--sshloginfile FILE]", todo.size(),
                            (script.parent_path() / "jobs.txt").string(), script.string());
  } else {
    const fs::path script = study::EmitSlurm(sd, todo, a.slurm, spec.name);
    if (todo.empty()) formsim::Logger()->info("Slurm: every run is complete; nothing to submit");
    else formsim::Logger()->info("Slurm: a job array of {} tasks; submit with: sbatch {}", todo.size(), script.string());
  }
  formsim::Logger()->info("then: formsim report {}", sd.dir.string());
  return kExitOk;
}

struct Tally {
  std::size_t complete = 0, expectation_missed = 0, failed = 0, interrupted = 0;
};

int RunLocally(const SweepArgs& a, const study::SweepDir& sd, const std::vector<const study::RunRecord*>& todo,
               std::size_t skipped) {
  const std::string self = SelfExe();
  const int width = a.jobs > 0 ? a.jobs : study::AvailableCores();
  // The cores are shared out between the processes (each run's --threads; results do not depend on it), so
  // that --jobs 2 on 2 cores runs 2 threads in all, not 4 that take turns.
  const std::string threads = std::to_string(std::max(1, study::AvailableCores() / width));
  std::vector<study::PoolJob> jobs;
  for (const study::RunRecord* r : todo) {
    const fs::path out = sd.dir / r->out;
    std::error_code ec;
    fs::remove(sd.dir / study::kExitsDir / (r->id + ".json"), ec);
    jobs.push_back({{self, "run", "--progress", "off", "--threads", threads, (sd.dir / r->world).string(), "--out", out.string()},
                    (sd.dir / study::kLogsDir / (r->id + ".txt")).string()});
  }
  formsim::Logger()->info("sweep: {} runs, {} complete already (kept), {} to run on {} processes", sd.runs.size(), skipped,
                          todo.size(), width);
  SweepProgress progress(todo.size(), SweepProgressMode(a.progress));
  Tally tally;
  study::PoolOptions opt;
  opt.jobs = width;
  opt.stop = &g_sweep_stop;
  opt.on_event = [&](int index, const study::PoolResult& res) {
    if (index < 0) return progress.Tick();
    const study::RunRecord& r = *todo[static_cast<std::size_t>(index)];
    const fs::path log = sd.dir / study::kLogsDir / (r.id + ".txt");
    const bool ok = res.started && (res.exit_code == kExitOk || res.exit_code == kExitExpectationFailed);
    const bool stopped = g_sweep_stop.load() && (res.exit_code == 130 || res.exit_code == 143 || res.exit_code == 137);
    const std::string msg = res.started ? (ok ? "" : LastErrorLine(log)) : res.spawn_error;
    study::WriteExitRecord(sd.dir, r.id, {res.exit_code, msg, res.wall_time_s, "local"});
    if (ok) ++tally.complete;
    if (res.exit_code == kExitExpectationFailed) ++tally.expectation_missed;
    if (stopped) ++tally.interrupted;
    else if (!ok) {
      ++tally.failed;
      formsim::Logger()->warn("run {} failed (exit {}): {}", r.id, res.exit_code, msg);
    }
    progress.Finished(!ok && !stopped);
  };
  {
    g_sweep_stop.store(false);
    const SweepSignals signals;
    study::RunPool(jobs, opt);
  }
  progress.Finish();
  const std::size_t not_started = todo.size() - tally.complete - tally.failed - tally.interrupted;
  formsim::Logger()->info("sweep: {} complete ({} missed an expectation), {} failed, {} interrupted, {} not started; "
                          "report: formsim report {}", tally.complete + skipped, tally.expectation_missed, tally.failed,
                          tally.interrupted, g_sweep_stop.load() ? not_started : 0, sd.dir.string());
  if (g_sweep_stop.load()) return 128 + (g_sweep_signal.load() ? g_sweep_signal.load() : SIGINT);
  return tally.failed ? kExitFailure : kExitOk;
}

int SweepCommand(const SweepArgs& a) {
  const auto t0 = Clock::now();
  const study::SweepSpec spec = study::LoadSweep(a.sweep);
  const std::vector<study::RunSpec> runs = study::Expand(spec);
  // Each expanded world as formsim run reads it: the schema, then the controller section against the
  // table of controller types (runner/controller_registry.hpp).
  const study::Validator validate = [](const std::string& path) {
    const scenario::Scenario sc = scenario::LoadScenario(path);
    Diagnostics diags;
    runner::CheckControllerSection(sc, diags);
    diags.ThrowIfErrors();
    return study::ResolvedWorld{sc.seed, formsim::Fnv1a64Hex(sc.text)};
  };
  const study::SweepDir sd = study::PrepareSweepDir(spec, runs, a.out, validate);
  study::WriteTaskScript(sd, a.formsim_bin.empty() ? SelfExe() : a.formsim_bin);
  std::vector<const study::RunRecord*> todo;
  std::vector<std::string> todo_ids;
  std::size_t stale = 0;
  for (const study::RunRecord& r : sd.runs) {
    const study::RunState s = study::ReadRunState(sd.dir / r.out, r.world_hash);
    if (s == study::RunState::kComplete) continue;
    if (s == study::RunState::kStale) ++stale;
    todo.push_back(&r);
    todo_ids.push_back(r.id);
  }
  formsim::Logger()->info("{}: {} runs expanded and validated into {} in {:.2f} s", a.sweep, sd.runs.size(), sd.dir.string(),
                          std::chrono::duration<double>(Clock::now() - t0).count());
  if (stale) formsim::Logger()->info("{} runs are complete but their world changed since: they run again", stale);
  if (a.dry_run) {
    formsim::Logger()->info("--dry-run: {} runs would run; manifest {}", todo.size(), (sd.dir / study::kManifestFile).string());
    return kExitOk;
  }
  if (a.emit != "none") return Emit(a, spec, sd, todo_ids);
  return RunLocally(a, sd, todo, sd.runs.size() - todo.size());
}

}  // namespace

void AddSweepCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("sweep", "Expand a sweep file (sweeps/README.md) and run it: locally as a process pool, "
                                          "or as job files for GNU parallel or a Slurm job array");
  auto a = std::make_shared<SweepArgs>();
  cmd->add_option("SWEEP", a->sweep, "Sweep file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Sweep folder: worlds/, runs/, jobs.jsonl (shared by every engine)")->required();
  cmd->add_option("--jobs,-j", a->jobs, "Runs at a time (default: the cores available; for --emit parallel: -j)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--emit", a->emit, "none (run here), parallel (GNU parallel job file) or slurm (sbatch job array)")
      ->check(CLI::IsMember({"none", "parallel", "slurm"}))
      ->capture_default_str();
  cmd->add_flag("--dry-run", a->dry_run, "Expand and validate only: write worlds/ and jobs.jsonl, run nothing");
  cmd->add_option("--formsim-bin", a->formsim_bin, "formsim as the job files call it (default: this binary's path)");
  cmd->add_option("--slurm-throttle", a->slurm.throttle, "At most N array tasks at a time (sbatch --array=...%N)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--slurm-time", a->slurm.time_limit, "Time limit per task (sbatch --time), e.g. 00:10:00");
  cmd->add_option("--slurm-partition", a->slurm.partition, "Partition (sbatch --partition)");
  cmd->add_option("--slurm-mem", a->slurm.mem, "Memory per task (sbatch --mem), e.g. 1G");
  cmd->add_option("--progress", a->progress, "auto (a line redrawn on a terminal), bar, lines or off")
      ->check(CLI::IsMember({"auto", "bar", "lines", "off"}))
      ->capture_default_str();
  cmd->footer(
      "Resumable: rerunning keeps every run whose run.json says complete and whose world is unchanged, and\n"
      "reruns interrupted, failed and changed ones. A run that exits 3 (an expectation missed) is complete.\n"
      "Exit codes: 0 every run complete, 1 some run failed (each recorded in exits/<id>.json and logs/<id>.txt),\n"
      "2 bad sweep file or a run's world refused (nothing was run), 130/143 stopped by SIGINT/SIGTERM\n"
      "(running children are terminated; their run.json says \"interrupted\").");
  cmd->callback([&ctx, a] { ctx.exit_code = SweepCommand(*a); });
}

}  // namespace formsim::apps
