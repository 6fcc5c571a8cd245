// formsim run [WORLD] [--out DIR] [--video FILE] [--frames DIR]: runs a world headless and writes the run
// directory; optionally renders while simulating (the same frames `formsim render DIR` makes later).

#include <algorithm>
#include <chrono>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "command.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/runner/scene.hpp"
#include "progress.hpp"
#include "render_options.hpp"
#ifdef FORMSIM_HAVE_RENDER
#include "formsim/render/run_data.hpp"
#endif

namespace formsim::apps {
namespace {

namespace fs = std::filesystem;

// Significant digits of the real-time factor in the run's last log line: 1012x, 92.3x, 0.471x.
constexpr int kFactorDigits = 3;

std::atomic<bool> g_stop{false};  // set by SIGINT or SIGTERM; the runner polls it once per tick
std::atomic<int> g_signal{0};     // the signal that stopped the run (exit code 128 + signal)
static_assert(std::atomic<bool>::is_always_lock_free, "signal handler needs a lock-free flag");
static_assert(std::atomic<int>::is_always_lock_free, "signal handler needs a lock-free flag");
void OnStopSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

// SIGINT (Ctrl-C) and SIGTERM (what Slurm, `timeout` and container runtimes send) both end the run
// cleanly; the previous handlers come back when the run is over.
class StopSignals {
 public:
  StopSignals() : int_(std::signal(SIGINT, OnStopSignal)), term_(std::signal(SIGTERM, OnStopSignal)) {}
  ~StopSignals() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void (*int_)(int);
  void (*term_)(int);
};

// Every output folder a flag names is created (and must be writable) before anything runs, so an
// unwritable output is a bad-input error (exit 2) whichever flag names it.
void PrepareOutputFolder(const fs::path& dir, const std::string& flag) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(SourceLocation{flag}, "cannot create the output folder '" + dir.string() + "'" + (ec ? ": " + ec.message() : ""));
  const fs::path probe = dir / ".formsim-write-test";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) throw InputError(SourceLocation{flag}, "cannot write into the output folder '" + dir.string() + "'");
  std::fclose(f);
  fs::remove(probe, ec);
}

struct RunArgs {
  std::string world, out, progress = "auto";
  std::vector<std::string> expect, set;
  std::optional<long long> seed;
  int threads = 0;  // 0 = the cores available
#ifdef FORMSIM_HAVE_RENDER
  bool view = false;  // --view: write OUT/view.html at the end
  RenderArgs render;
#endif
};

#ifdef FORMSIM_HAVE_RENDER
render::TickSample ToSample(const runner::RecordedTick& r) {
  render::TickSample s;
  s.tick = r.tick;
  s.t = r.t;
  for (const auto& x : r.robots) s.robots.push_back({x.x, x.y, x.yaw, x.est_x, x.est_y, x.est_yaw, x.x_e, x.y_e, x.alpha_e, x.ctrl_iter});
  for (std::size_t k = 0; k < r.s_ij.size(); ++k) s.edges.push_back({r.s_ij[k], r.desired[k], r.error[k]});
  return s;
}
#endif

int RunCommand(RunArgs a, CLI::App* cmd) {
  const std::string path = a.world.empty() ? DefaultWorld() : a.world;
  std::vector<scenario::Override> overrides;  // --set in order, then --seed: applied after the world's own `set:`
  for (const std::string& s : a.set) overrides.push_back(scenario::ParseOverride(s, {"--set " + s, 0, 0, ""}));
  if (a.seed) overrides.push_back({"seed", std::to_string(*a.seed), {"--seed " + std::to_string(*a.seed), 0, 0, ""}});
  const auto prepare0 = std::chrono::steady_clock::now();
  runner::PreparedWorld pw = runner::Prepare(path, overrides);
  const double prepare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - prepare0).count();
  if (pw.scenario.controller.enabled && runner::ControllerTypeOf(pw.scenario).door == runner::ControllerDoor::kPython)  // before any output
    throw InputError(pw.scenario.controller.type_location, runner::PythonControllerError(pw.scenario));
  for (const std::string& e : a.expect) {  // flags add to (and for the same metric, replace) the world's `expect:`
    const scenario::Expectation x = scenario::ParseExpectation(e, {"", 0, 0, "--expect " + e});
    auto& list = pw.scenario.expect;
    list.erase(std::remove_if(list.begin(), list.end(), [&](const auto& y) { return y.metric == x.metric; }), list.end());
    list.push_back(x);
  }
  const std::string dir = a.out.empty() ? (fs::path("runs") / pw.scenario.name).string() : a.out;
  for (const auto& w : pw.scenario.warnings) formsim::Logger()->warn("{}", w);
  for (const auto& m : pw.models)
    for (const auto& w : m.warnings) formsim::Logger()->warn("{}", w);
  for (const auto& w : pw.warnings) formsim::Logger()->warn("{}", w.Format());

  PrepareOutputFolder(dir, "--out");
#ifdef FORMSIM_HAVE_RENDER
  PrepareOutputFolder(fs::path(a.render.video).parent_path(), "--video");
#endif

  runner::RunOptions opt;
  opt.out_dir = dir;
  opt.stop = &g_stop;
  opt.threads = a.threads;
  opt.prepare_time = prepare_s;
#ifdef FORMSIM_HAVE_RENDER
  // Render while simulating: set up (and check the outputs, fonts, ffmpeg) before anything runs.
  std::unique_ptr<render::RenderPipeline> pipeline;
  if (!a.render.video.empty() || !a.render.frames_dir.empty()) {
    const scenario::RenderSpec& ws = pw.scenario.render;  // the world's settings, unless a flag says otherwise
    auto from_world = [&](const char* flag) { return cmd->count(flag) == 0; };
    if (ws.width && from_world("--width")) a.render.width = *ws.width;
    if (ws.height && from_world("--height")) a.render.height = *ws.height;
    if (ws.fps && from_world("--fps")) a.render.fps = *ws.fps;
    if (ws.trail && from_world("--trail")) a.render.trail_s = *ws.trail;
    if (ws.camera_width && from_world("--camera-width")) a.render.camera_width = *ws.camera_width;
    if (ws.camera_center && from_world("--camera-center")) a.render.camera_center = {(*ws.camera_center)[0], (*ws.camera_center)[1]};
    if (ws.camera && from_world("--camera")) a.render.camera = scenario::ToString(*ws.camera);
    CheckRenderArgs(a.render, "formsim run");
    render::RenderSettings settings = SettingsFrom(a.render);
    settings.video_path = a.render.video;
    settings.frames_dir = a.render.frames_dir;
    pipeline = std::make_unique<render::RenderPipeline>(render::ParseScene(runner::SceneJson(pw), dir + "/scene.json"), settings);
    opt.on_record = [&pipeline](const runner::RecordedTick& r) { pipeline->OnSample(ToSample(r)); };
  }
#endif
  const long long total_steps = std::llround(pw.scenario.duration / pw.scenario.physics.dt);
  Progress progress("run", total_steps, "steps", ProgressMode(a.progress));
  opt.progress = [&](double f) { progress.Update(std::llround(f * static_cast<double>(total_steps))); };

  g_stop.store(false);
  g_signal.store(0);
  runner::RunResult r;
  try {
    const StopSignals signals;
    r = runner::Run(pw, opt);
#ifdef FORMSIM_HAVE_RENDER
    if (pipeline && r.summary.status == "complete") {
      pipeline->Finish();
      if (!a.render.video.empty()) formsim::Logger()->info("wrote {} ({} frames)", a.render.video, pipeline->frames_drawn());
    }
    // An interrupted or failed run leaves its video unfinished: the pipeline's destructor discards it.
#endif
  } catch (const std::exception& e) {
    progress.Finish();
    runner::MarkRunFailed(dir, e.what());  // run.json says "failed", never "running"
    throw;                                 // main reports it (exit 1, or 2 for an InputError)
  }
  progress.Finish();
  const runner::RunSummary& s = r.summary;
  formsim::Logger()->info("{}: {} after {} steps, {:.2f} s simulated in {:.2f} s ({}x real time) -> {}", path, s.status, s.steps,
               s.sim_time, s.timing.wall_time, FormatSignificant(s.real_time_factor, kFactorDigits), dir);
  [[maybe_unused]] bool view_failed = false;
#ifdef FORMSIM_HAVE_RENDER
  if (a.view) {  // also for a failed or interrupted run: its page shows what was recorded, and why it ended
    try {
      WriteRunView(dir, {}, /*allow_partial=*/true);
    } catch (const std::exception& e) {
      formsim::Logger()->error("--view: {}", e.what());
      view_failed = true;
    }
  }
#endif
  if (s.status == "failed") {
    formsim::Logger()->error("{}", s.error);
    return kExitFailure;
  }
  if (s.status != "complete") return 128 + (g_signal.load() ? g_signal.load() : SIGINT);
  if (!r.judgement.verdict.empty()) formsim::Logger()->info("verdict: {} (summary.json: verdict, edges[].verdict)", r.judgement.verdict);
  const std::vector<std::string> failures = r.judgement.Failures();
  for (const std::string& f : failures) formsim::Logger()->error("{}", f);
  if (!failures.empty()) return kExitExpectationFailed;
  if (view_failed) return kExitFailure;
  if (!r.judgement.expectations.empty()) formsim::Logger()->info("all {} expectations met", r.judgement.expectations.size());
  return kExitOk;
}

}  // namespace

// The world `formsim run` runs without an argument: the paper's scenario, from the installed share folder
// (or the source tree of a build-tree binary); else worlds/ in the current folder.
std::string DefaultWorld() {
  const fs::path rel = fs::path("worlds") / kDefaultWorldName;
  const fs::path found = FindData(rel, rel);
  return found.empty() ? rel.string() : found.string();
}

void AddRunCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("run", "Run a world file headless: trace.csv, formation.csv, summary.json, run.json, "
                                        "scene.json in the output folder");
  auto args = std::make_shared<RunArgs>();
  cmd->add_option("WORLD", args->world, std::string("World file (default: worlds/") + kDefaultWorldName + ")")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output folder (default: runs/<world name>)");
#ifdef FORMSIM_HAVE_RENDER
  AddRenderOptions(cmd, args->render, /*with_progress=*/false);  // the run's own progress bar covers rendering
  cmd->add_flag("--view", args->view,
                "At the end, write the run's replay page OUT/view.html (as 'formsim view OUT': one HTML file, opens "
                "from the file system)");
#endif
  std::string metrics;  // the world file's `expect:` metrics (scenario::ExpectationMetrics)
  for (const auto& m : scenario::ExpectationMetrics())
    metrics += (metrics.empty() ? "" : ", ") + std::string(m.name) + (std::string(m.name) == "verdict" ? "=converged|not_converged" : "");
  cmd->add_option("--expect", args->expect,
                  "METRIC=LIMIT: a threshold on the run's metrics (repeatable; adds to the world's 'expect:'); "
                  "a violated one exits with code 3. Metrics: " + metrics);
  cmd->add_option("--set", args->set,
                  "KEY=VALUE: change one world key before the run (repeatable, applied in order; dotted paths as in "
                  "sweeps: comms.loss=0.2, robots[1].start.yaw=0.5, controller.type=consensus; VALUE is YAML); "
                  "validated like the world file and recorded in run.json");
  cmd->add_option("--seed", args->seed, "The run's seed (the world's 'seed' key; same as --set seed=N)");
  cmd->add_option("--threads", args->threads,
                  "Threads for the per-robot stages (sensing, estimation, the controllers' rounds) and the physics "
                  "shards; 0 = the cores available. Results are the same bytes for every count")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--progress", args->progress, "auto (bar on a terminal), bar, lines or off")
      ->check(CLI::IsMember({"auto", "bar", "lines", "off"}))
      ->capture_default_str();
  cmd->footer(
      "Render settings may also come from the world file's 'render' section; flags override them.\n"
      "Exit codes: 0 complete, 1 runtime failure (also a physics health failure; run.json says \"failed\"),\n"
      "2 bad world file, URDF or flags, or an output folder (--out, --video, --frames) that cannot be\n"
      "created or written (nothing was run), 3 complete but an expectation ('expect:' or --expect) was\n"
      "violated, "
      "130 interrupted by Ctrl-C (SIGINT), 143 by SIGTERM (files\n"
      "written so far are kept as *.partial; run.json says \"interrupted\"; a video being rendered is not\n"
      "left looking complete).");
  cmd->callback([&ctx, args, cmd] { ctx.exit_code = RunCommand(*args, cmd); });
}

}  // namespace formsim::apps
