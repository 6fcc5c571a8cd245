// formsim render RUNDIR: re-renders a finished run from its directory (no simulation): an MP4 video,
#include "command.hpp"
#ifndef FORMSIM_HAVE_RENDER
namespace formsim::apps {
void AddRenderCommand(CLI::App& /*app*/, CommandContext& /*ctx*/) {}  // built without render/
}  // namespace formsim::apps
#else
// PNG frames, or one PNG at a given time.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "command.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/render/pipeline.hpp"
#include "formsim/render/run_data.hpp"
#include "progress.hpp"

namespace formsim::apps {
namespace {

struct RenderArgs {
  std::string run_dir;
  std::string video;
  std::string frames_dir;
  std::optional<double> frame_at;
  std::string png;
  int width = 1280, height = 720;
  double fps = 30.0;
  int msaa = 0;
  std::vector<double> camera_center;
  double camera_width = 0.0;
  double trail_s = 5.0;
  double error_scale_m = 0.10;
  bool no_grid = false, no_edge_labels = false;
  std::string ffmpeg = "ffmpeg", preset = "veryfast";
  int crf = 20;
  std::string font = render::kDefaultFont, bold_font = render::kDefaultBoldFont;
  std::string progress = "auto";
};

[[noreturn]] void BadFlag(const std::string& msg) { throw InputError(SourceLocation{"formsim render", 0, 0, {}}, msg); }

render::RenderSettings SettingsFrom(const RenderArgs& a) {
  render::RenderSettings s;
  s.renderer.width = a.width;
  s.renderer.height = a.height;
  s.renderer.msaa_samples = a.msaa;
  s.renderer.font_path = a.font;
  s.renderer.bold_font_path = a.bold_font;
  s.frames.aspect = static_cast<double>(a.width) / a.height;
  s.frames.trail_seconds = a.trail_s;
  s.frames.edge_error_scale_m = a.error_scale_m;
  s.frames.grid = !a.no_grid;
  s.frames.edge_labels = !a.no_edge_labels;
  if (a.camera_width > 0.0 || !a.camera_center.empty()) {
    if (a.camera_width <= 0.0) BadFlag("--camera-center needs --camera-width");
    render::Camera c;
    c.width_m = a.camera_width;
    if (a.camera_center.size() == 2) c.center = {a.camera_center[0], a.camera_center[1]};
    s.frames.camera = c;
  }
  s.fps = a.fps;
  s.ffmpeg = a.ffmpeg;
  s.x264_preset = a.preset;
  s.crf = a.crf;
  return s;
}

int Run(RenderArgs a) {
  if (a.width <= 0 || a.height <= 0 || a.width % 2 || a.height % 2)
    BadFlag("--width and --height must be even and positive (H.264 yuv420p)");
  if (!(a.fps > 0.0)) BadFlag("--fps must be positive");
  if (a.camera_width < 0.0) BadFlag("--camera-width must be positive");
  if (!(a.error_scale_m > 0.0)) BadFlag("--error-scale must be positive");
  if (a.trail_s < 0.0) BadFlag("--trail must not be negative");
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
    spdlog::info("wrote {} (t = {:.3f} s)", png, frame.time_s);
    if (a.video.empty() && a.frames_dir.empty()) return kExitOk;
  }

  settings.video_path = a.video;
  settings.frames_dir = a.frames_dir;
  const std::int64_t total =
      render::FrameSchedule::FrameCount(run.samples.front().t, run.samples.back().t, settings.fps);
  const Progress::Mode mode = a.progress == "bar"     ? Progress::Mode::kBar
                              : a.progress == "lines" ? Progress::Mode::kLines
                              : a.progress == "off"   ? Progress::Mode::kQuiet
                                                      : Progress::Mode::kAuto;
  render::RenderPipeline pipeline(run.scene, settings);
  {
    Progress progress("render", total, "frames", mode);
    for (const render::TickSample& s : run.samples) {
      pipeline.OnSample(s);
      progress.Update(pipeline.frames_drawn());
    }
    pipeline.Finish();
    progress.Update(pipeline.frames_drawn());
  }
  if (!a.video.empty()) spdlog::info("wrote {} ({} frames, {}x{}, {} fps)", a.video, pipeline.frames_drawn(), a.width, a.height, a.fps);
  if (!a.frames_dir.empty()) spdlog::info("wrote {} PNG frames into {}", pipeline.frames_drawn(), a.frames_dir);
  return kExitOk;
}

}  // namespace

void AddRenderCommand(CLI::App& app, CommandContext& ctx) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a finished run's directory to an MP4 video or PNG frames");
  cmd->add_option("RUNDIR", args->run_dir, "Run directory written by 'formsim run --out'")->required();
  cmd->add_option("--video", args->video, "Write an MP4 video (H.264, yuv420p); default RUNDIR/video.mp4 when no "
                                          "other output is asked for");
  cmd->add_option("--frames", args->frames_dir, "Write every frame as DIR/frame_NNNNNN.png");
  cmd->add_option("--frame-at", args->frame_at, "Write the one frame at time T [s] as a PNG");
  cmd->add_option("--png", args->png, "File for --frame-at (default RUNDIR/frame_<T>s.png)");
  cmd->add_option("--width", args->width, "Image width [px], even")->capture_default_str();
  cmd->add_option("--height", args->height, "Image height [px], even")->capture_default_str();
  cmd->add_option("--fps", args->fps, "Video frame rate [frames/s]")->capture_default_str();
  cmd->add_option("--msaa", args->msaa, "Anti-aliasing: 0 = analytic edge coverage (fast), 2..8 = multisampling samples (slow on llvmpipe)")->capture_default_str();
  cmd->add_option("--camera-center", args->camera_center, "Camera centre X,Y [m] (default: fit the scene)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--camera-width", args->camera_width, "Width of the view [m] (default: fit the scene)");
  cmd->add_option("--trail", args->trail_s, "Trail length [s] (0: none)")->capture_default_str();
  cmd->add_option("--error-scale", args->error_scale_m, "Separation error drawn fully red [m]")->capture_default_str();
  cmd->add_flag("--no-grid", args->no_grid, "No metric grid");
  cmd->add_flag("--no-edge-labels", args->no_edge_labels, "No error labels on the formation edges");
  cmd->add_option("--ffmpeg", args->ffmpeg, "ffmpeg program (name in PATH or path)")->capture_default_str();
  cmd->add_option("--preset", args->preset, "libx264 preset (ultrafast .. veryslow)")->capture_default_str();
  cmd->add_option("--crf", args->crf, "libx264 quality, lower is better (0..51)")->capture_default_str()->check(CLI::Range(0, 51));
  cmd->add_option("--font", args->font, "Regular TrueType font")->capture_default_str();
  cmd->add_option("--bold-font", args->bold_font, "Bold TrueType font")->capture_default_str();
  cmd->add_option("--progress", args->progress, "auto (bar on a terminal), bar, lines or off")
      ->check(CLI::IsMember({"auto", "bar", "lines", "off"}))
      ->capture_default_str();
  cmd->callback([args, &ctx] { ctx.exit_code = Run(*args); });
}

}  // namespace formsim::apps
#endif  // FORMSIM_HAVE_RENDER
