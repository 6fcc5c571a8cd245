#include "formsim/render/pipeline.hpp"

#include <cstdio>
#include <filesystem>

#include "formsim/core/diagnostics.hpp"

namespace formsim::render {
namespace {
FrameBuilderOptions WithAspect(FrameBuilderOptions f, const RendererOptions& r) {
  return f;
}
}  // namespace

RenderPipeline::RenderPipeline(const Scene& scene, RenderSettings settings, FrameCallback on_frame)
    : settings_(std::move(settings)),
      builder_(scene, WithAspect(settings_.frames, settings_.renderer)),
      schedule_(settings_.fps),
      renderer_(settings_.renderer),
      on_frame_(std::move(on_frame)) {
  namespace fs = std::filesystem;
  if (!settings_.frames_dir.empty()) {
    std::error_code ec;
    fs::create_directories(settings_.frames_dir, ec);
    if (ec || !fs::is_directory(settings_.frames_dir))
      throw InputError(SourceLocation{settings_.frames_dir, 0, 0, {}},
                       "cannot create the frames directory: " + ec.message());
  }
  if (!settings_.video_path.empty()) {
    VideoOptions v;
    v.path = settings_.video_path;
    v.width = settings_.renderer.width;
    v.height = settings_.renderer.height;
    v.fps = settings_.fps;
    v.ffmpeg = settings_.ffmpeg;
    v.preset = settings_.x264_preset;
    v.crf = settings_.crf;
    video_ = std::make_unique<VideoEncoder>(v);
  }
}

RenderPipeline::~RenderPipeline() = default;

void RenderPipeline::OnSample(const TickSample& sample) {
  builder_.Push(sample);
  const std::int64_t first = schedule_.next_index();
  const int due = schedule_.DueAt(sample.t);
  if (due == 0) return;
  const Frame frame = builder_.Build();
  const Image& image = renderer_.Draw(frame);
  for (std::int64_t k = first; k < first + due; ++k) {
    if (video_) video_->AddFrame(image);
    if (!settings_.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(k));
      WritePng(image, (std::filesystem::path(settings_.frames_dir) / name).string(), settings_.png_compression);
    }
    if (on_frame_) on_frame_(k, schedule_.TimeOf(k), image);
  }
}

void RenderPipeline::Finish() {
  if (video_) video_->Finish();
}

}  // namespace formsim::render
