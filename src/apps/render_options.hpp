// Render options shared by `formsim render` and `formsim run --video`: the flags, their checks and the
// render::RenderSettings they make.
#pragma once
#ifdef FORMSIM_HAVE_RENDER
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/render/pipeline.hpp"
#include "progress.hpp"

namespace formsim::apps {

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
  std::string camera = "auto";  // auto | fit | follow
  double trail_s = 5.0;
  double error_scale_m = 0.10;
  bool no_grid = false, no_edge_labels = false;
  std::string ffmpeg = "ffmpeg", preset = "veryfast";
  int crf = 20;
  std::string font = render::kDefaultFont, bold_font = render::kDefaultBoldFont;
  std::string progress = "auto";
};

inline render::RenderSettings SettingsFrom(const RenderArgs& a) {
  auto BadFlag = [](const std::string& msg) { throw InputError(SourceLocation{"formsim", 0, 0, {}}, msg); };
  render::RenderSettings s;
  s.renderer.width = a.width;
  s.renderer.height = a.height;
  s.renderer.msaa_samples = a.msaa;
  s.renderer.font_path = a.font;
  s.renderer.bold_font_path = a.bold_font;
  s.frames.trail_seconds = a.trail_s;
  s.frames.edge_error_scale_m = a.error_scale_m;
  s.frames.grid = !a.no_grid;
  s.frames.edge_labels = !a.no_edge_labels;
  s.frames.camera_mode = a.camera == "follow" ? render::CameraMode::kFollow
                         : a.camera == "fit"  ? render::CameraMode::kFit
                                              : render::CameraMode::kAuto;
  if (a.camera == "follow") {  // the camera moves with the team: --camera-width is the view's width
    if (!a.camera_center.empty()) BadFlag("--camera follow moves the camera with the team: leave out --camera-center");
    s.frames.follow_width_m = a.camera_width;
  } else if (a.camera_width > 0.0 || !a.camera_center.empty()) {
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

// Adds --video, --frames, --width, --height, --fps, --msaa, camera, trail, HUD, ffmpeg and font options.
void AddRenderOptions(CLI::App* cmd, RenderArgs& a, bool with_progress = true);
// Throws InputError (exit 2) for a bad combination of flags; `who` names the command in the message.
void CheckRenderArgs(const RenderArgs& a, const std::string& who);
Progress::Mode ProgressMode(const std::string& name);

}  // namespace formsim::apps
#endif
