// Rendering during a run (samples fed live) and re-rendering from the run directory give the same
// frames, byte for byte.
#include <gtest/gtest.h>

#include <filesystem>

#include "formsim/core/hash.hpp"
#include "formsim/render/pipeline.hpp"
#include "synthetic_run.hpp"
#include "test_util.hpp"

namespace formsim::render {
namespace {

std::vector<std::string> FrameHashes(const Scene& scene, const std::vector<TickSample>& samples) {
  RenderSettings s;
  s.renderer.width = 320;
  s.renderer.height = 180;
  std::vector<std::string> hashes;
  RenderPipeline p(scene, s, [&](std::int64_t, double, const Image& img) {
    hashes.push_back(Fnv1a64Hex(std::string_view(reinterpret_cast<const char*>(img.rgba.data()), img.rgba.size())));
  });
  for (const TickSample& t : samples) p.OnSample(t);
  p.Finish();
  return hashes;
}

TEST(Rerender, FramesFromTheRunDirectoryEqualTheLiveFrames) {
  test::TempDir tmp("rerender");
  const RunData live = testing::MakeSyntheticRun({.robots = 3, .duration_s = 3.0});
  const auto live_hashes = FrameHashes(live.scene, live.samples);
  testing::WriteRunDirectory(live, tmp.str());
  const RunData replay = LoadRunDirectory(tmp.str());
  const auto replay_hashes = FrameHashes(replay.scene, replay.samples);
  ASSERT_EQ(live_hashes.size(), 91u);  // 3 s at 30 fps, both ends
  EXPECT_EQ(live_hashes, replay_hashes);
  // And --frame-at T gives the video's frame at T.
  RendererOptions ro;
  ro.width = 320;
  ro.height = 180;
  FrameBuilderOptions fo;
  Renderer r(ro);
  const Image& at = r.Draw(BuildFrameAt(replay, fo, 2.0));
  EXPECT_EQ(Fnv1a64Hex(std::string_view(reinterpret_cast<const char*>(at.rgba.data()), at.rgba.size())),
            live_hashes[60]);
}

}  // namespace
}  // namespace formsim::render
