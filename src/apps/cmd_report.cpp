// formsim report DIR: the report of a sweep folder (runs.csv, cells.csv, report.md and its plots), made by
// tools/sweep_report.py with Debian's python3-pandas, python3-scipy and python3-matplotlib, after each complete
// run's replay page (formsim view: runs/<id>/view.html, which report.md links).
#include <spawn.h>
#include <sys/wait.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "command.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/study/sweep_dir.hpp"

extern char** environ;

namespace formsim::apps {
namespace {
namespace fs = std::filesystem;

struct ReportArgs {
  std::string dir, python = "/usr/bin/python3", script;
  std::vector<std::string> metrics;
  bool no_plots = false, no_views = false;
};

// The report script: --script, $FORMSIM_REPORT_SCRIPT, then the data dirs (command.hpp).
std::string FindReportScript(const std::string& given) {
  if (!given.empty()) {
    if (!fs::exists(given)) throw InputError(SourceLocation{given}, "report script not found");
    return given;
  }
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("FORMSIM_REPORT_SCRIPT")) candidates.emplace_back(env);
  for (const fs::path& p : DataCandidates("sweep_report.py", fs::path("tools") / "sweep_report.py")) candidates.push_back(p);
  std::string tried;
  for (const fs::path& p : candidates) {
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
    tried += "\n  " + p.string();
  }
  throw InputError(SourceLocation{"sweep_report.py"},
                   "the report script was not found (pass --script or set FORMSIM_REPORT_SCRIPT); looked in:" + tried);
}

// Raises the logger's level to at least `level` for its lifetime.
class LogLevelAtLeast {
 public:
  explicit LogLevelAtLeast(spdlog::level::level_enum level) : before_(formsim::Logger()->level()) {
    formsim::Logger()->set_level(std::max(before_, level));
  }
  ~LogLevelAtLeast() { formsim::Logger()->set_level(before_); }
  LogLevelAtLeast(const LogLevelAtLeast&) = delete;
  LogLevelAtLeast& operator=(const LogLevelAtLeast&) = delete;

 private:
  spdlog::level::level_enum before_;
};

// Each complete run's replay page, runs/<id>/view.html (formsim view), which report.md links. A run whose
// page cannot be made is reported and left without a link.
void WriteRunViews(const study::SweepDir& sweep) {
#ifdef FORMSIM_HAVE_RENDER
  if (const std::string why = ViewerMissing(); !why.empty()) {
    formsim::Logger()->warn("no replay pages: {}", why);
    return;
  }
  std::size_t written = 0;
  for (const study::RunRecord& r : sweep.runs) {
    const fs::path run_dir = sweep.dir / r.out;
    if (study::ReadRunState(run_dir, r.world_hash) != study::RunState::kComplete) continue;
    try {
      const LogLevelAtLeast quiet(spdlog::level::warn);  // one line for all the pages, not one per run
      WriteRunView(run_dir.string());
      ++written;
    } catch (const std::exception& e) {
      formsim::Logger()->warn("{}: no replay page: {}", run_dir.string(), e.what());
    }
  }
  formsim::Logger()->info("wrote the replay pages of {} runs (runs/<id>/view.html)", written);
#else
  (void)sweep;
#endif
}

int Report(const ReportArgs& a) {
  const study::SweepDir sweep = study::ReadSweepDir(a.dir);  // a bad or unprepared folder is an input error here, with its place
  if (!a.no_views) WriteRunViews(sweep);
  std::vector<std::string> args = {a.python, FindReportScript(a.script), a.dir};
  for (const std::string& m : a.metrics) {
    args.push_back("--metric");
    args.push_back(m);
  }
  if (a.no_plots) args.push_back("--no-plots");
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, a.python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0)
    throw InputError(SourceLocation{a.python}, std::string("cannot start Python (") + std::strerror(rc) +
                                                   "): install python3-pandas python3-scipy python3-matplotlib, or pass --python");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status)) return kExitFailure;
  const int code = WEXITSTATUS(status);
  return code == 0 ? kExitOk : code == kExitBadInput ? kExitBadInput : kExitFailure;
}

}  // namespace

void AddReportCommand(CLI::App& app, CommandContext& ctx) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Report a sweep folder: runs.csv, cells.csv (mean, std, 95 % CI per cell), "
                                               "report.md with plots");
  cmd->add_option("DIR", a->dir, "Sweep folder written by 'formsim sweep --out'")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--metric", a->metrics, "A runs.csv column to plot (repeatable; default: formation_rms_max, "
                                          "settle_time_max, y_e_rms_max)");
  cmd->add_flag("--no-plots", a->no_plots, "Only the CSV files and report.md's tables");
  cmd->add_flag("--no-views", a->no_views, "No replay page per run (by default each complete run gets runs/<id>/view.html, "
                                           "as 'formsim view' writes it, and report.md links it)");
  cmd->add_option("--python", a->python, "Python with pandas, scipy and matplotlib")->capture_default_str();
  cmd->add_option("--script", a->script, "Report script (default: the installed tools/sweep_report.py)");
  cmd->footer("Outputs are written atomically into DIR/report/; rerunning on the same runs gives the same bytes.\n"
              "Exit codes: 0 written, 1 the script failed, 2 not a sweep folder.");
  cmd->callback([a, &ctx] { ctx.exit_code = Report(*a); });
}

}  // namespace formsim::apps
