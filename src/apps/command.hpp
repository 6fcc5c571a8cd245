// The formsim CLI is a set of subcommands, each in its own cmd_*.cpp, registered by main.cpp.
// Exit codes: 0 success; 1 runtime failure; 2 bad input (world file, URDF, flags, JSON), nothing run;
// 3 (formsim run) complete but an expectation was violated;
// 130 interrupted by SIGINT (outputs left marked incomplete).
#pragma once
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace formsim::apps {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitExpectationFailed = 3;  // the run completed but violated an `expect:` threshold
inline constexpr int kExitInterrupted = 130;

// The world run when `formsim run` is given none (in worlds/).
inline constexpr const char* kDefaultWorldName = "paper_three_robots.yaml";
std::string DefaultWorld();

// A folder formsim's data may be in: an installed share/formsim (worlds/, models/, plot_run.py) or the
// source tree (worlds/, models/, tools/plot_run.py).
struct DataDir {
  std::filesystem::path root;
  bool source_tree = false;
};
// In the order searched: $FORMSIM_DATA_DIR, <binary>/../share/formsim, the source tree the binary was
// built from (a fallback for build-tree binaries), the configured install prefix's share/formsim.
std::vector<DataDir> DataDirs();
// The file `installed` (relative to share/formsim) or `in_source` (relative to the source tree) in each
// data dir, in search order; FindData returns the first that exists, or an empty path.
std::vector<std::filesystem::path> DataCandidates(const std::filesystem::path& installed,
                                                  const std::filesystem::path& in_source);
std::filesystem::path FindData(const std::filesystem::path& installed, const std::filesystem::path& in_source);

struct CommandContext {
  int exit_code = kExitOk;
};

// Each adds its subcommand to `app`; the subcommand's callback stores its exit code in ctx.exit_code.
void AddRunCommand(CLI::App& app, CommandContext& ctx);
void AddModelCommand(CLI::App& app, CommandContext& ctx);
void AddDmpcSolveCommand(CLI::App& app, CommandContext& ctx);
void AddRenderCommand(CLI::App& app, CommandContext& ctx);
void AddPlotCommand(CLI::App& app, CommandContext& ctx);
void AddSweepCommand(CLI::App& app, CommandContext& ctx);
void AddReportCommand(CLI::App& app, CommandContext& ctx);
void AddViewCommand(CLI::App& app, CommandContext& ctx);

// `formsim view`'s work (cmd_view.cpp; builds with render/ only): checks RUN_DIR, writes its page to
// `out_file` (default RUN_DIR/view.html) atomically and returns the path. Throws InputError for bad input
// (nothing written); `max_mb` is the page's data budget [MB].
std::string WriteRunView(const std::string& run_dir, const std::string& out_file = {}, bool allow_partial = false,
                         double max_mb = 40.0);
// Empty when the viewer's files (its code and uPlot's) are found; else why not.
std::string ViewerMissing();

}  // namespace formsim::apps
