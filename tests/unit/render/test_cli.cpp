// `formsim render` and `formsim plot` on good and bad input: exit codes, messages, files left behind.
#include <gtest/gtest.h>

#include <filesystem>

#include "formsim/render/image.hpp"
#include "synthetic_run.hpp"
#include "test_util.hpp"

namespace formsim::render {
namespace {

namespace fs = std::filesystem;
using test::RunCommand;
using test::TempDir;

constexpr int kExitBadInput = 2;
const std::string kFormsim = std::string(FORMSIM_BINARY_DIR) + "/src/apps/formsim";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 1.0, .record_every = 4}),
                               tmp_ / "run");
  }
  std::string Run() const { return tmp_ / "run"; }
  TempDir tmp_{"cli"};
};

const char* kSmall = " --width 320 --height 180 --preset ultrafast --progress off";

TEST_F(Cli, RendersAVideo) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --video " + (tmp_ / "v.mp4") + kSmall);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(tmp_ / "v.mp4"));
}

TEST_F(Cli, FrameAtWritesOnePngOfTheConfiguredSize) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --frame-at 0.5 --png " + (tmp_ / "f.png") + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image img = ReadPng(tmp_ / "f.png");
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 180);
}

TEST_F(Cli, FramesDirectoryGetsEveryFrame) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --frames " + (tmp_ / "frames") + kSmall);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(tmp_ / "frames/frame_000000.png"));
  EXPECT_TRUE(fs::exists(tmp_ / "frames/frame_000030.png"));
  EXPECT_FALSE(fs::exists(tmp_ / "frames/frame_000031.png"));
}

TEST_F(Cli, UnknownRunDirectoryExitsTwoNamingIt) {
  const auto r = RunCommand(kFormsim + " render /nonexistent/formsim-run --video " + (tmp_ / "v.mp4") + kSmall);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/formsim-run"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp_ / "v.mp4"));
}

TEST_F(Cli, TraceFromAnotherVersionExitsTwoNamingTheFile) {
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.2}), tmp_ / "v2", 2);
  const auto r = RunCommand(kFormsim + " render " + (tmp_ / "v2") + kSmall);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find(tmp_ / "v2/run.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("format_version 2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp_ / "v2/video.mp4"));
}

TEST_F(Cli, UnwritableOutputExitsTwoNamingIt) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --video /nonexistent/dir/v.mp4" + kSmall);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/dir/v.mp4"), std::string::npos) << r.output;
}

TEST_F(Cli, FfmpegMissingFromPathExitsTwoAndLeavesNoVideo) {
  const auto r = RunCommand("env PATH=/nonexistent " + kFormsim + " render " + Run() + " --video " +
                            (tmp_ / "v.mp4") + kSmall);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("ffmpeg"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp_ / "v.mp4"));
  EXPECT_FALSE(fs::exists(tmp_ / "v.mp4.partial"));
}

TEST_F(Cli, FfmpegOptionNamingAMissingProgramExitsTwo) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --video " + (tmp_ / "v.mp4") +
                            " --ffmpeg /nonexistent/ffmpeg" + kSmall);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/ffmpeg"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp_ / "v.mp4"));
}

TEST_F(Cli, OddWidthExitsTwo) {
  const auto r = RunCommand(kFormsim + " render " + Run() + " --width 321 --progress off");
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
}

TEST_F(Cli, PlotWritesTheFourFigures) {
  const auto r = RunCommand(kFormsim + " plot " + Run() + " --out " + (tmp_ / "plots") + " --dpi 60");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"path_errors.png", "separations.png", "trajectories.png", "estimation_error.png"}) {
    EXPECT_TRUE(fs::exists(tmp_ / (std::string("plots/") + name))) << name;
    EXPECT_FALSE(fs::exists(tmp_ / (std::string("plots/") + name + ".partial"))) << name;
  }
}

TEST_F(Cli, PlotOfAnotherVersionExitsTwo) {
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.2}), tmp_ / "v2", 2);
  const auto r = RunCommand(kFormsim + " plot " + (tmp_ / "v2"));
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("run.json"), std::string::npos) << r.output;
}

TEST_F(Cli, PlotIntoAnUnwritableDirectoryExitsTwo) {
  const auto r = RunCommand(kFormsim + " plot " + Run() + " --out /proc/formsim-plots");
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_NE(r.output.find("/proc/formsim-plots"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace formsim::render
