#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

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
  VideoOptions o;
  o.path = out;
  o.width = kW;
  o.height = kH;
  o.ffmpeg = "/nonexistent/bin/ffmpeg";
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
  VideoOptions o;
  o.path = "/nonexistent/dir/out.mp4";
  o.width = kW;
  o.height = kH;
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
  VideoOptions o;
  o.path = out;
  o.width = kW;
  o.height = kH;
  o.ffmpeg = "false";  // starts, reads nothing, exits 1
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
