// Renderer throughput: drawing alone, drawing + H.264 encoding, and the paper scenario's 45 s video
// end to end (run directory → MP4). Figures are recorded in BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "formsim/render/pipeline.hpp"
#include "synthetic_run.hpp"

namespace fr = formsim::render;

namespace {

constexpr double kFps = 30.0;

const fr::RunData& Run(int robots) {
  static std::map<int, fr::RunData> runs;
  auto it = runs.find(robots);
  if (it == runs.end()) {
    fr::testing::SyntheticRunOptions o;
    o.robots = robots;
    o.duration_s = 45.0;
    o.record_every = 8;  // one row per video frame (1/30 s at dt = 1/240 s)
    it = runs.emplace(robots, fr::testing::MakeSyntheticRun(o)).first;
  }
  return it->second;
}

// Frames of the run at 30 fps, built once (the frame builder is not what is measured here).
std::vector<fr::Frame> Frames(int robots, int width, int height, int count) {
  const fr::RunData& run = Run(robots);
  fr::FrameBuilderOptions fo;
  fr::FrameBuilder builder(run.scene, fo);
  std::vector<fr::Frame> frames;
  for (const fr::TickSample& s : run.samples) {
    builder.Push(s);
    if (s.tick >= 240 * 5) frames.push_back(builder.Build());  // after 5 s the trails are full
    if (static_cast<int>(frames.size()) == count) break;
  }
  return frames;
}

fr::Renderer MakeRenderer(int w, int h, int msaa = 0) {
  fr::RendererOptions ro;
  ro.width = w;
  ro.height = h;
  ro.msaa_samples = msaa;
  return fr::Renderer(ro);
}

std::unique_ptr<fr::VideoEncoder> StartEncoder(int w, int h, const std::string& path) {
  fr::VideoOptions vo;
  vo.path = path;
  vo.width = w;
  vo.height = h;
  vo.fps = kFps;
  return std::make_unique<fr::VideoEncoder>(vo);
}

void BM_Draw(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0)), w = static_cast<int>(state.range(1)),
            h = static_cast<int>(state.range(2));
  const auto frames = Frames(robots, w, h, 60);
  fr::Renderer renderer = MakeRenderer(w, h, state.range(3) >= 0 ? static_cast<int>(state.range(3)) : 0);
  renderer.Draw(frames.front());  // the static layer (grid, every reference path) is drawn once per camera
  std::size_t k = 0;
  for (auto _ : state) {
    const fr::Image& img = renderer.Draw(frames[k++ % frames.size()]);
    benchmark::DoNotOptimize(img.rgba.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Draw + encode (encode_only: the same frames drawn beforehand, through ffmpeg alone: the baseline).
void DrawEncode(benchmark::State& state, bool encode_only) {
  const int robots = static_cast<int>(state.range(0)), w = static_cast<int>(state.range(1)),
            h = static_cast<int>(state.range(2));
  const auto frames = Frames(robots, w, h, 60);
  fr::Renderer renderer = MakeRenderer(w, h);
  std::vector<fr::Image> drawn;
  if (encode_only)
    for (const fr::Frame& f : frames) drawn.push_back(renderer.Draw(f));
  const std::string path = (std::filesystem::temp_directory_path() / "formsim_bench_render.mp4").string();
  auto encoder = StartEncoder(w, h, path);
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % frames.size();
    encoder->AddFrame(encode_only ? drawn[i] : renderer.Draw(frames[i]));
  }
  encoder->Finish();  // the encoder's tail is part of the cost
  std::filesystem::remove(path);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_DrawEncode(benchmark::State& state) { DrawEncode(state, false); }
void BM_EncodeOnly(benchmark::State& state) { DrawEncode(state, true); }

// The paper scenario (3 robots, 45 s, dt = 1/240 s, every tick recorded) from its run directory to
// an MP4 at 1280x720, 30 fps: load, build, draw, encode. Reports the real-time factor.
void BM_PaperVideoEndToEnd(benchmark::State& state) {
  const std::string dir = (std::filesystem::temp_directory_path() / "formsim_bench_paper_run").string();
  fr::testing::SyntheticRunOptions o;
  fr::testing::WriteRunDirectory(fr::testing::MakeSyntheticRun(o), dir);
  const std::string video = dir + "/video.mp4";
  double seconds = 0.0;
  std::int64_t frames = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const fr::RunData run = fr::LoadRunDirectory(dir);
    fr::RenderSettings settings;
    settings.video_path = video;
    fr::RenderPipeline pipeline(run.scene, settings);
    for (const fr::TickSample& s : run.samples) pipeline.OnSample(s);
    pipeline.Finish();
    frames = pipeline.frames_drawn();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double video_s = static_cast<double>(frames) / kFps;
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["x_realtime"] = video_s * static_cast<double>(state.iterations()) / seconds;
  std::filesystem::remove_all(dir);
}

}  // namespace

BENCHMARK(BM_Draw)->ArgNames({"robots", "w", "h", "msaa"})->Args({3, 1280, 720, -1})->Args({100, 1280, 720, -1})->Args({1000, 1280, 720, -1})->Args({3, 1920, 1080, -1})->Args({100, 1920, 1080, -1})->Args({3, 1280, 720, 4})->Args({100, 1280, 720, 4})->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_DrawEncode)->ArgNames({"robots", "w", "h"})->Args({3, 1280, 720})->Args({100, 1280, 720})->Args({1000, 1280, 720})->Args({3, 1920, 1080})->Args({100, 1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(4.0)->UseRealTime();
BENCHMARK(BM_EncodeOnly)->ArgNames({"robots", "w", "h"})->Args({3, 1280, 720})->Args({3, 1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(4.0)->UseRealTime();
BENCHMARK(BM_PaperVideoEndToEnd)->Unit(benchmark::kSecond)->Iterations(1);

BENCHMARK_MAIN();
