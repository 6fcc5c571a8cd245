#include "render_options.hpp"
#ifdef FORMSIM_HAVE_RENDER
#include <cmath>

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

namespace {

// Ranges of the render flags (docs/rendering.md): beyond them a flag is a mistake, not a choice.
constexpr double kMaxFps = 240.0;           // the default physics rate: more frames per second only repeat states
constexpr int kMaxImageSidePx = 8192;       // OSMesa's largest viewport here; 8K video
constexpr double kMaxTrailS = 86400.0;      // a day, the longest time a world may give
constexpr double kMaxCameraWidthM = 1e6;    // far beyond the world's coordinate range (10 km)
constexpr double kMaxCameraCenterM = 1e6;
constexpr double kMaxErrorScaleM = 1e6;

}  // namespace

void CheckRenderArgs(const RenderArgs& a, const std::string& who) {
  auto bad = [&](const std::string& msg) { throw InputError(SourceLocation{who, 0, 0, {}}, msg); };
  auto within = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (a.width <= 0 || a.height <= 0 || a.width % 2 || a.height % 2 || a.width > kMaxImageSidePx || a.height > kMaxImageSidePx)
    bad("--width and --height must be even, positive and at most " + std::to_string(kMaxImageSidePx) + " (H.264 yuv420p)");
  if (!within(a.fps, 0.0, kMaxFps) || !(a.fps > 0.0)) bad("--fps must be a number in (0, 240] frames/s");
  if (!within(a.camera_width, 0.0, kMaxCameraWidthM)) bad("--camera-width must be a number in [0, 1e6] m (0: fit the scene)");
  for (double c : a.camera_center)
    if (!within(c, -kMaxCameraCenterM, kMaxCameraCenterM)) bad("--camera-center must be two numbers in [-1e6, 1e6] m");
  if (!within(a.error_scale_m, 0.0, kMaxErrorScaleM) || !(a.error_scale_m > 0.0)) bad("--error-scale must be a number in (0, 1e6] m");
  if (!within(a.trail_s, 0.0, kMaxTrailS)) bad("--trail must be a number in [0, 86400] s");
  if (a.frame_at && !within(*a.frame_at, 0.0, kMaxTrailS)) bad("--frame-at must be a time in [0, 86400] s");
}

Progress::Mode ProgressMode(const std::string& name) {
  return name == "bar" ? Progress::Mode::kBar : name == "lines" ? Progress::Mode::kLines
         : name == "off" ? Progress::Mode::kQuiet : Progress::Mode::kAuto;
}

}  // namespace formsim::apps
#endif
