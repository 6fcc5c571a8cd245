#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/render/pipeline.hpp"
#include "synthetic_run.hpp"
#include "test_util.hpp"

namespace formsim::render {
namespace {

namespace fs = std::filesystem;
using test::RunCommand;
using test::TempDir;

constexpr int kW = 320, kH = 180;
constexpr double kFps = 30.0;
constexpr int kFrameCountTol = 1;  // ffprobe's frame count vs duration x fps [frames]

std::string Probe(const std::string& file, const std::string& entry) {
  const auto r = RunCommand("ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=" + entry +
                            " -of default=noprint_wrappers=1:nokey=1 '" + file + "'");
  std::string out = r.output;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

VideoOptions SmallEncoder(const std::string& path, const std::string& ffmpeg = "ffmpeg") {
  VideoOptions o;
  o.path = path;
  o.width = kW;
  o.height = kH;
  o.ffmpeg = ffmpeg;
  return o;
}

RenderSettings SmallVideo(const std::string& path) {
  RenderSettings s;
  s.renderer.width = kW;
  s.renderer.height = kH;
  s.fps = kFps;
  s.video_path = path;
  s.x264_preset = "ultrafast";
  return s;
}

TEST(Video, FfprobeSeesH264AtTheConfiguredSizeAndFrameCount) {
  TempDir tmp("video");
  const double duration_s = 2.0;
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = duration_s, .record_every = 2});
  const std::string out = tmp / "out.mp4";
  RenderPipeline p(run.scene, SmallVideo(out));
  for (const TickSample& s : run.samples) p.OnSample(s);
  EXPECT_FALSE(fs::exists(out)) << "the video must not look complete before Finish()";
  p.Finish();
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
  EXPECT_EQ(Probe(out, "codec_name"), "h264");
  EXPECT_EQ(Probe(out, "pix_fmt"), "yuv420p");
  EXPECT_EQ(Probe(out, "width"), std::to_string(kW));
  EXPECT_EQ(Probe(out, "height"), std::to_string(kH));
  const double duration = std::stod(Probe(out, "duration"));
  const long frames = std::stol(Probe(out, "nb_read_frames"));
  EXPECT_NEAR(static_cast<double>(frames), duration * kFps, kFrameCountTol);
  EXPECT_NEAR(static_cast<double>(frames), duration_s * kFps + 1, kFrameCountTol);
}

TEST(Video, MissingFfmpegIsAClearErrorAndLeavesNoFile) {
  TempDir tmp("video_noffmpeg");
  const std::string out = tmp / "out.mp4";
  const VideoOptions o = SmallEncoder(out, "/nonexistent/bin/ffmpeg");
  try {
    VideoEncoder e(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bin/ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST(Video, UnwritableOutputIsNamed) {
  const VideoOptions o = SmallEncoder("/nonexistent/dir/out.mp4");
  try {
    VideoEncoder e(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/out.mp4"), std::string::npos) << e.what();
  }
}

TEST(Video, FfmpegFailingMidwayLeavesNoCompleteLookingVideo) {
  TempDir tmp("video_fail");
  const std::string out = tmp / "out.mp4";
  const VideoOptions o = SmallEncoder(out, "false");  // starts, reads nothing, exits 1
  Image img;
  img.width = kW;
  img.height = kH;
  img.rgba.assign(static_cast<std::size_t>(kW * kH * 4), 128);
  EXPECT_THROW(
      {
        VideoEncoder e(o);
        for (int i = 0; i < 50; ++i) e.AddFrame(img);
        e.Finish();
      },
      std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST(Video, AnAbandonedEncodeLeavesNoCompleteLookingVideo) {
  TempDir tmp("video_abandon");
  const std::string out = tmp / "out.mp4";
  {
    const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.5, .record_every = 8});
    RenderPipeline p(run.scene, SmallVideo(out));
    for (const TickSample& s : run.samples) p.OnSample(s);
  }  // no Finish(): as when an exception unwinds a render
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace formsim::render

namespace formsim::render {
namespace {

constexpr double kDecodedMeanAbsTol = 3.0;  // mean |decoded - drawn| over all RGB samples [8-bit levels]
constexpr int kDecodedFlatTol = 6;          // inside a flat area [8-bit levels]

// The decoded video shows the drawn colours: the colour conversion and its tags agree.
TEST(Video, DecodedFrameMatchesTheDrawnImage) {
  test::TempDir tmp("video_colour");
  const std::string out = tmp / "out.mp4";
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.2, .record_every = 8});
  Image first;
  RenderSettings s = SmallVideo(out);
  s.crf = 10;
  RenderPipeline p(run.scene, s, [&](std::int64_t k, double, const Image& img) {
    if (k == 0) first = img;
  });
  for (const TickSample& t : run.samples) p.OnSample(t);
  p.Finish();
  const std::string raw = tmp / "f0.rgb";
  const auto r = test::RunCommand("ffmpeg -v error -y -i '" + out + "' -frames:v 1 -f rawvideo -pix_fmt rgb24 '" + raw + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string bytes = ReadFile(raw);
  ASSERT_EQ(bytes.size(), static_cast<std::size_t>(kW * kH * 3));
  double sum = 0.0;
  for (int i = 0; i < kW * kH; ++i)
    for (int c = 0; c < 3; ++c)
      sum += std::abs(static_cast<int>(static_cast<std::uint8_t>(bytes[static_cast<std::size_t>(3 * i + c)])) -
                      static_cast<int>(first.rgba[static_cast<std::size_t>(4 * i + c)]));
  EXPECT_LT(sum / (kW * kH * 3.0), kDecodedMeanAbsTol);
  // A flat patch of ground near the bottom right corner.
  const int x = kW - 8, y = kH - 8;
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(static_cast<std::uint8_t>(bytes[static_cast<std::size_t>(3 * (y * kW + x) + c)]),
                first.rgba[static_cast<std::size_t>(4 * (y * kW + x) + c)], kDecodedFlatTol);
}

}  // namespace
}  // namespace formsim::render
