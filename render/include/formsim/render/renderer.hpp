// Off-screen top-view renderer: OSMesa (llvmpipe, no display, no GPU), multisampled framebuffer
// object, FreeType text. Draws a plain Frame; knows nothing of the simulator.
#pragma once
#include <memory>
#include <string>

#include "formsim/render/frame.hpp"
#include "formsim/render/image.hpp"

namespace formsim::render {

inline constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
inline constexpr const char* kDefaultBoldFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";

struct RendererOptions {
  int width = 1280;   // [px], even (H.264 yuv420p needs even sizes)
  int height = 720;   // [px], even
  // Anti-aliasing. 0 (default): every fill and stroke gets a 1-px alpha fringe (analytic coverage),
  // drawn straight into the OSMesa framebuffer over a cached static layer. 2..8: a multisampled
  // framebuffer object instead (about 4x slower on llvmpipe).
  int msaa_samples = 0;
  std::string font_path = kDefaultFont;
  std::string bold_font_path = kDefaultBoldFont;
  double ui_scale = 0.0;  // text and line size factor; 0: height / 720
};

// A rectangle of the image [px] (x right, y down).
struct Viewport {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};

// Maps world metres to pixel coordinates (x right, y down, origin at the top-left pixel's corner): the
// camera's region, as large as it fits, centred in a viewport (by default the whole image).
struct ViewTransform {
  ViewTransform(const Camera& camera, int width, int height);
  ViewTransform(const Camera& camera, int width, int height, Viewport viewport);
  Vec2 ToPixel(Vec2 world) const;
  Vec2 ToWorld(Vec2 pixel) const;
  double px_per_m = 1.0;
  Camera camera;
  int width = 0, height = 0;
  Vec2 origin_px;  // where the camera's centre is drawn [px]
};

// Where a frame's parts went [px]: the region the camera's view was fitted into, and the panels
// (empty rectangles for panels the frame has not).
struct FrameLayout {
  Viewport scene, hud, legend;
};

class Renderer {
 public:
  // Creates the OSMesa context and framebuffers. Throws InputError for bad sizes or a missing font
  // file (naming it), std::runtime_error when OSMesa fails.
  explicit Renderer(RendererOptions options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws `frame`; the returned image stays valid until the next Draw. Deterministic: the same frame
  // gives the same bytes.
  const Image& Draw(const Frame& frame);
  const RendererOptions& options() const { return options_; }
  // The world-to-pixel map of the last Draw: the camera's region placed beside (or below) the HUD and
  // legend panels, so that no panel covers the scene. Requires a Draw before.
  const ViewTransform& view() const;
  const FrameLayout& layout() const;

 private:
  struct Impl;
  RendererOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace formsim::render
