// formsim run [WORLD] [--out DIR]: runs a world headless and writes the run directory.
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::apps {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};  // set by SIGINT; the runner polls it once per tick
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");
void OnSigint(int) { g_stop.store(true); }

}  // namespace

// The world `formsim run` runs without an argument: the paper's scenario, from the source tree or the
// installed share folder.
std::string DefaultWorld() {
  for (const fs::path& p : {fs::path(FORMSIM_SOURCE_DIR) / "worlds" / kDefaultWorldName,
                           fs::path(FORMSIM_INSTALL_DATADIR) / "worlds" / kDefaultWorldName})
    if (fs::exists(p)) return p.string();
  return (fs::path("worlds") / kDefaultWorldName).string();
}

void AddRunCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("run", "Run a world file headless: trace.csv, run.json, scene.json in the output folder");
  auto world = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("WORLD", *world, std::string("World file (default: ") + kDefaultWorldName + ")")->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "Output folder (default: runs/<world name>)");
  cmd->footer(
      "Exit codes: 0 complete, 1 runtime failure, 2 bad world file or URDF (nothing was run),\n"
      "130 interrupted by Ctrl-C (files written so far are kept as *.partial; run.json says \"interrupted\").");
  cmd->callback([&ctx, world, out] {
    const std::string path = world->empty() ? DefaultWorld() : *world;
    runner::PreparedWorld pw = runner::Prepare(path);
    const std::string dir = out->empty() ? (fs::path("runs") / pw.scenario.name).string() : *out;
    for (const auto& m : pw.models)
      for (const auto& w : m.warnings) spdlog::warn("{}", w);
    runner::RunOptions opt;
    opt.out_dir = dir;
    opt.stop = &g_stop;
    auto previous = std::signal(SIGINT, OnSigint);
    const runner::RunResult r = runner::Run(pw, opt);
    std::signal(SIGINT, previous);
    spdlog::info("{}: {} after {} steps, {:.2f} s simulated in {:.2f} s ({:.0f}x real time) -> {}", path, r.status, r.steps,
                 r.sim_time, r.wall_time, r.real_time_factor, dir);
    ctx.exit_code = r.status == "complete" ? kExitOk : kExitInterrupted;
  });
}

}  // namespace formsim::apps
