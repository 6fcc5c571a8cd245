// formsim report DIR: the report of a sweep folder (runs.csv, cells.csv, report.md and its plots), made by
// tools/sweep_report.py with Debian's python3-pandas, python3-scipy and python3-matplotlib.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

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
  bool no_plots = false;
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

int Report(const ReportArgs& a) {
  study::ReadSweepDir(a.dir);  // a bad or unprepared folder is an input error here, with its place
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
  cmd->add_option("--python", a->python, "Python with pandas, scipy and matplotlib")->capture_default_str();
  cmd->add_option("--script", a->script, "Report script (default: the installed tools/sweep_report.py)");
  cmd->footer("Outputs are written atomically into DIR/report/; rerunning on the same runs gives the same bytes.\n"
              "Exit codes: 0 written, 1 the script failed, 2 not a sweep folder.");
  cmd->callback([a, &ctx] { ctx.exit_code = Report(*a); });
}

}  // namespace formsim::apps
