// formsim view RUNDIR [--out FILE.html]: the run as one self-contained HTML page (docs/viewer.md): the top
// view with a time slider, linked to plots of its errors, that opens from the file system.
#include "command.hpp"
#ifndef FORMSIM_HAVE_RENDER
namespace formsim::apps {
void AddViewCommand(CLI::App& /*app*/, CommandContext& /*ctx*/) {}  // built without render/
}  // namespace formsim::apps
#else
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/render/run_data.hpp"
#include "formsim/render/view_page.hpp"

namespace formsim::apps {
namespace fs = std::filesystem;
namespace {

constexpr double kMaxViewMb = 4096.0;  // --max-mb's upper bound

struct ViewArgs {
  std::string run_dir, out;
  bool allow_partial = false;
  double max_mb = 40.0;
};

// One asset of the page: installed in share/formsim/viewer/, or in the source tree (viewer/src/ for
// formsim's own, viewer/node_modules/ for uPlot, which tools/install-deps.sh installs with npm).
std::string Asset(const std::string& installed, const std::string& in_source, const char* hint) {
  std::string tried;
  for (const fs::path& p : DataCandidates(fs::path("viewer") / installed, fs::path("viewer") / in_source)) {
    if (fs::exists(p)) return ReadFile(p.string());
    tried += "\n  " + p.string();
  }
  throw InputError(SourceLocation{installed, 0, 0, {}}, std::string("the viewer's file was not found (") + hint + "); looked in:" + tried);
}

render::ViewAssets LoadAssets() {
  constexpr const char* kOwn = "a formsim installation without its share/formsim/viewer folder";
  constexpr const char* kNpm = "run 'bash tools/install-deps.sh', which installs uPlot into viewer/node_modules with npm";
  render::ViewAssets a;
  a.page_html = Asset("page.html", "src/page.html", kOwn);
  a.viewer_js = Asset("viewer.js", "src/viewer.js", kOwn);
  a.viewer_css = Asset("viewer.css", "src/viewer.css", kOwn);
  a.uplot_js = Asset("uPlot.iife.min.js", "node_modules/uplot/dist/uPlot.iife.min.js", kNpm);
  a.uplot_css = Asset("uPlot.min.css", "node_modules/uplot/dist/uPlot.min.css", kNpm);
  a.uplot_license = Asset("uPlot.LICENSE", "node_modules/uplot/LICENSE", kNpm);
  return a;
}

std::string ReadIfExists(const fs::path& p) { return fs::exists(p) ? ReadFile(p.string()) : std::string(); }

// The output can be written: its folder, or the nearest folder above it that exists (the rest is created
// when the page is written), takes a file (a probe, removed at once; root passes every access() check).
// Checked before anything is read; nothing is created before the page is made.
void CheckOutput(const fs::path& out) {
  if (fs::is_directory(out)) throw InputError(SourceLocation{"--out", 0, 0, {}}, "'" + out.string() + "' is a folder; name a file");
  fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  while (!fs::exists(dir, ec) && dir.has_parent_path() && dir.parent_path() != dir) dir = dir.parent_path();
  const fs::path probe = dir / ".formsim-write-test";
  std::FILE* f = fs::is_directory(dir, ec) ? std::fopen(probe.c_str(), "wb") : nullptr;
  if (!f)
    throw InputError(SourceLocation{"--out", 0, 0, {}},
                     (dir == out.parent_path() ? "cannot write into the folder '" : "cannot create the folder '") +
                         out.parent_path().string() + "'");
  std::fclose(f);
  fs::remove(probe, ec);
}

}  // namespace

std::string ViewerMissing() {
  try {
    LoadAssets();
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string WriteRunView(const std::string& run_dir, const std::string& out_file, bool allow_partial, double max_mb) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir(run_dir);
  if (fs::is_directory(dir) && !fs::exists(dir / "run.json") && fs::exists(dir / "sweep.json"))
    throw InputError(SourceLocation{(dir / "run.json").string(), 0, 0, {}},
                     "missing: this is a sweep folder, not a run; 'formsim report " + run_dir + "' writes a page for each of its runs");
  const render::RunInfo info = render::ReadRunInfo(run_dir);  // not a run, another format version: exit 2
  if (info.status == "running" && !allow_partial) {
    std::string partial;
    for (const char* name : {"trace.csv", "formation.csv", "scene.json"})
      if (fs::exists(dir / (std::string(name) + ".partial"))) partial += std::string(partial.empty() ? "" : ", ") + name + ".partial";
    throw InputError(SourceLocation{(dir / "run.json").string(), 0, 0, "status"},
                     "the run is still being written (status 'running'" + (partial.empty() ? std::string() : "; " + partial) +
                         "): view it when it has ended, or pass --allow-partial to view what it has recorded so far");
  }
  // At most 4 GB of arrays (a page no browser opens; inf or 1e300 overflowed the byte count).
  if (!(max_mb > 0.0 && max_mb <= kMaxViewMb))
    throw InputError(SourceLocation{"--max-mb", 0, 0, {}}, "must be in (0, " + std::to_string(static_cast<int>(kMaxViewMb)) + "] MB");
  const fs::path out = out_file.empty() ? dir / "view.html" : fs::path(out_file);
  CheckOutput(out);
  auto lap = [last = start]() mutable {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    return ms;
  };
  const render::ViewAssets assets = LoadAssets();
  const double assets_ms = lap();
  const render::RunData run = render::LoadRunDirectory(run_dir);
  const double read_ms = lap();
  std::string summary = ReadIfExists(dir / "summary.json");
  if (summary.empty()) summary = ReadIfExists(dir / "summary.json.partial");
  render::ViewOptions opt;
  opt.max_data_bytes = static_cast<std::size_t>(std::llround(max_mb * 1e6));
  std::string name = fs::weakly_canonical(dir).filename().string();
  const render::ViewPage page = render::BuildViewPage(run, ReadFile((dir / "run.json").string()), summary, name, assets, opt);
  const double build_ms = lap();
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  WriteFileAtomically(out.string(), page.html);
  formsim::Logger()->debug("formsim view: checks and the viewer's files {:.1f} ms, reading the run {:.1f} ms, the page {:.1f} ms, writing it {:.1f} ms",
                           assets_ms, read_ms, build_ms, lap());
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string every = page.stride == 1 ? "every recorded tick" : "one recorded tick in " + std::to_string(page.stride);
  formsim::Logger()->info("wrote {} ({:.1f} MB: {} frames of {} robots, {}; {:.2f} s) - open it in a browser", out.string(),
                          static_cast<double>(page.html.size()) / 1e6, page.frames, run.scene.robots.size(), every, secs);
  return out.string();
}

void AddViewCommand(CLI::App& app, CommandContext& ctx) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Write a run's replay as one self-contained HTML page: the top view with a time slider, linked to plots of "
              "its formation, path and estimation errors (opens from the file system, no server, no network)");
  cmd->add_option("RUNDIR", a->run_dir, "Run directory written by 'formsim run' (also a sweep's runs/<id>)")->required();
  cmd->add_option("--out", a->out, "The page to write (default RUNDIR/view.html)");
  cmd->add_flag("--allow-partial", a->allow_partial,
                "View a run that is still being written (run.json status 'running'): what it has recorded so far");
  cmd->add_option("--max-mb", a->max_mb,
                  "Budget of the page's data [MB, before base64]: a larger run keeps every k-th recorded tick (the page "
                  "says which); peaks between them stay in the plots")
      ->capture_default_str();
  cmd->footer(
      "The page is written atomically (FILE.partial, then renamed). In the page: drag to pan, wheel to zoom, click a\n"
      "robot or an edge to select it, click a plot to move the time there; space plays and pauses, arrows step.\n"
      "Exit codes: 0 written, 1 a write failed, 2 not a run directory, a run still being written, a file that does\n"
      "not match its scene (file:line), an output that cannot be written (nothing was written).");
  cmd->callback([a, &ctx] {
    WriteRunView(a->run_dir, a->out, a->allow_partial, a->max_mb);
    ctx.exit_code = kExitOk;
  });
}

}  // namespace formsim::apps
#endif  // FORMSIM_HAVE_RENDER
