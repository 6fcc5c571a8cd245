#include "render_options.hpp"
#ifdef FORMSIM_HAVE_RENDER

namespace formsim::apps {

void AddRenderOptions(CLI::App* cmd, RenderArgs& a, bool with_progress) {
  cmd->add_option("--video", a.video, "Write an MP4 video (H.264, yuv420p, written to a temporary name and moved into place when complete)");
  cmd->add_option("--frames", a.frames_dir, "Write every frame as DIR/frame_NNNNNN.png");
  cmd->add_option("--width", a.width, "Image width [px], even")->capture_default_str();
  cmd->add_option("--height", a.height, "Image height [px], even")->capture_default_str();
  cmd->add_option("--fps", a.fps, "Video frame rate [frames/s]")->capture_default_str();
  cmd->add_option("--msaa", a.msaa, "Anti-aliasing: 0 = analytic edge coverage (fast), 2..8 = multisampling samples (slow on llvmpipe)")->capture_default_str();
  cmd->add_option("--camera-center", a.camera_center, "Camera centre X,Y [m] (default: fit the scene)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--camera-width", a.camera_width, "Width of the view [m] (default: fit the scene; with --camera follow, the following view's width)");
  cmd->add_option("--camera", a.camera, "auto (follow the team when the scene is wider than 25 m, else fit), fit (the whole scene) or follow (centred on the team)")
      ->check(CLI::IsMember({"auto", "fit", "follow"}))
      ->capture_default_str();
  cmd->add_option("--trail", a.trail_s, "Trail length [s] (0: none)")->capture_default_str();
  cmd->add_option("--error-scale", a.error_scale_m, "Separation error drawn fully red [m]")->capture_default_str();
  cmd->add_flag("--no-grid", a.no_grid, "No metric grid");
  cmd->add_flag("--no-edge-labels", a.no_edge_labels, "No error labels on the formation edges");
  cmd->add_option("--ffmpeg", a.ffmpeg, "ffmpeg program (name in PATH or path)")->capture_default_str();
  cmd->add_option("--preset", a.preset, "libx264 preset (ultrafast .. veryslow)")->capture_default_str();
  cmd->add_option("--crf", a.crf, "libx264 quality, lower is better (0..51)")->capture_default_str()->check(CLI::Range(0, 51));
  cmd->add_option("--font", a.font, "Regular TrueType font")->capture_default_str();
  cmd->add_option("--bold-font", a.bold_font, "Bold TrueType font")->capture_default_str();
  if (!with_progress) return;
  cmd->add_option("--progress", a.progress, "auto (bar on a terminal), bar, lines or off")
      ->check(CLI::IsMember({"auto", "bar", "lines", "off"}))
      ->capture_default_str();
}

void CheckRenderArgs(const RenderArgs& a, const std::string& who) {
  auto bad = [&](const std::string& msg) { throw InputError(SourceLocation{who, 0, 0, {}}, msg); };
  if (a.width <= 0 || a.height <= 0 || a.width % 2 || a.height % 2)
    bad("--width and --height must be even and positive (H.264 yuv420p)");
  if (!(a.fps > 0.0)) bad("--fps must be positive");
  if (a.camera_width < 0.0) bad("--camera-width must be positive");
  if (!(a.error_scale_m > 0.0)) bad("--error-scale must be positive");
  if (a.trail_s < 0.0) bad("--trail must not be negative");
}

Progress::Mode ProgressMode(const std::string& name) {
  return name == "bar" ? Progress::Mode::kBar : name == "lines" ? Progress::Mode::kLines
         : name == "off" ? Progress::Mode::kQuiet : Progress::Mode::kAuto;
}

}  // namespace formsim::apps
#endif
