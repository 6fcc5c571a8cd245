// Sample stream → frames → outputs. The lead's runner feeds OnSample() at every recorded tick to
// render while simulating; `formsim render` feeds a run directory's samples. Same frames either way.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "formsim/render/frame_builder.hpp"
#include "formsim/render/renderer.hpp"
#include "formsim/render/video_encoder.hpp"

namespace formsim::render {

struct RenderSettings {
  RendererOptions renderer;        // size, anti-aliasing, fonts
  FrameBuilderOptions frames;      // camera, trails, HUD (aspect is set from renderer size)
  double fps = 30.0;               // video frame rate [frames/s], independent of the physics step
  std::string video_path;          // empty: no video
  std::string frames_dir;          // empty: no PNG frames; else DIR/frame_000000.png, ...
  int png_compression = 3;         // zlib level for frames
  std::string ffmpeg = "ffmpeg";   // program for the video
  std::string x264_preset = "veryfast";
  int crf = 20;
};

// Called for every frame drawn (after the outputs got it): frame index, frame time [s], image.
using FrameCallback = std::function<void(std::int64_t, double, const Image&)>;

class RenderPipeline {
 public:
  // Checks the outputs and starts the encoder. Throws InputError (bad settings, unwritable output,
  // ffmpeg missing, missing font).
  RenderPipeline(const Scene& scene, RenderSettings settings, FrameCallback on_frame = {});
  ~RenderPipeline();  // without Finish(): the video stays unfinished (no complete-looking file)

  // One recorded tick; draws and writes every frame that is due.
  void OnSample(const TickSample& sample);
  // Finishes the video (renames it into place).
  void Finish();
  std::int64_t frames_drawn() const { return schedule_.next_index(); }

 private:
  RenderSettings settings_;
  FrameBuilder builder_;
  FrameSchedule schedule_;
  Renderer renderer_;
  std::unique_ptr<VideoEncoder> video_;
  FrameCallback on_frame_;
};

}  // namespace formsim::render
