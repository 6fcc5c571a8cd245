// formsim render RUNDIR: re-renders a finished run from its directory (no simulation): an MP4 video,
#include "command.hpp"
#ifndef FORMSIM_HAVE_RENDER
namespace formsim::apps {
void AddRenderCommand(CLI::App& /*app*/, CommandContext& /*ctx*/) {}  // built without render/
}  // namespace formsim::apps
#else
// PNG frames, or one PNG at a given time.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "command.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/render/pipeline.hpp"
#include "formsim/render/run_data.hpp"
#include "new_folders.hpp"
#include "progress.hpp"
#include "render_options.hpp"

namespace formsim::apps {
namespace {

int Run(RenderArgs a) {
  CheckRenderArgs(a, "formsim render");
  namespace fs = std::filesystem;
  if (a.video.empty() && a.frames_dir.empty() && !a.frame_at) a.video = (fs::path(a.run_dir) / "video.mp4").string();

  const render::RunData run = render::LoadRunDirectory(a.run_dir);
  render::RenderSettings settings = SettingsFrom(a);

  if (a.frame_at) {
    std::string png = a.png;
    if (png.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%.3fs.png", *a.frame_at);
      png = (fs::path(a.run_dir) / name).string();
    }
    const render::Frame frame = render::BuildFrameAt(run, settings.frames, *a.frame_at);
    render::Renderer renderer(settings.renderer);
    render::WritePng(renderer.Draw(frame), png, 6);
    formsim::Logger()->info("wrote {} (t = {:.3f} s)", png, frame.time_s);
    if (a.video.empty() && a.frames_dir.empty()) return kExitOk;
  }

  settings.video_path = a.video;
  settings.frames_dir = a.frames_dir;
  NewFolders folders;  // a refused render (ffmpeg missing, a bad preset) leaves no empty frames folder
  folders.Expect(a.frames_dir);
  const std::int64_t total =
      render::FrameSchedule::FrameCount(run.samples.front().t, run.samples.back().t, settings.fps);
  const Progress::Mode mode = ProgressMode(a.progress);
  render::RenderPipeline pipeline(run.scene, settings);
  folders.Keep();
  {
    Progress progress("render", total, "frames", mode);
    for (const render::TickSample& s : run.samples) {
      pipeline.OnSample(s);
      progress.Update(pipeline.frames_drawn());
    }
    pipeline.Finish();
    progress.Update(pipeline.frames_drawn());
  }
  if (!a.video.empty()) formsim::Logger()->info("wrote {} ({} frames, {}x{}, {} fps)", a.video, pipeline.frames_drawn(), a.width, a.height, a.fps);
  if (!a.frames_dir.empty()) formsim::Logger()->info("wrote {} PNG frames into {}", pipeline.frames_drawn(), a.frames_dir);
  return kExitOk;
}

}  // namespace

void AddRenderCommand(CLI::App& app, CommandContext& ctx) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a finished run's directory to an MP4 video or PNG frames");
  cmd->add_option("RUNDIR", args->run_dir, "Run directory written by 'formsim run --out'")->required();
  cmd->add_option("--frame-at", args->frame_at, "Write the one frame at time T [s] as a PNG");
  cmd->add_option("--png", args->png, "File for --frame-at (default RUNDIR/frame_<T>s.png)");
  AddRenderOptions(cmd, *args);
  cmd->callback([args, &ctx] { ctx.exit_code = Run(*args); });
}

}  // namespace formsim::apps
#endif  // FORMSIM_HAVE_RENDER
