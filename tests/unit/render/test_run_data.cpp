#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/render/run_data.hpp"
#include "synthetic_run.hpp"
#include "test_util.hpp"

namespace formsim::render {
namespace {

using test::TempDir;

std::string ErrorOf(const std::string& dir) {
  try {
    LoadRunDirectory(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunData, ReadsBackExactlyWhatWasWritten) {
  TempDir tmp("rundata");
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 1.0});
  testing::WriteRunDirectory(run, tmp.str());
  const RunData back = LoadRunDirectory(tmp.str());
  ASSERT_EQ(back.samples.size(), run.samples.size());
  ASSERT_EQ(back.scene.robots.size(), 3u);
  EXPECT_EQ(back.scene.robots[1].name, "r2");
  EXPECT_EQ(back.scene.robots[0].visuals.size(), run.scene.robots[0].visuals.size());
  EXPECT_EQ(back.scene.edges.size(), 2u);
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const TickSample &a = run.samples[i], &b = back.samples[i];
    ASSERT_EQ(a.tick, b.tick);
    ASSERT_EQ(a.t, b.t);  // 17 significant digits: bit-exact
    for (std::size_t k = 0; k < a.robots.size(); ++k) {
      ASSERT_EQ(a.robots[k].x, b.robots[k].x);
      ASSERT_EQ(a.robots[k].yaw, b.robots[k].yaw);
      ASSERT_EQ(a.robots[k].est_y, b.robots[k].est_y);
      ASSERT_EQ(a.robots[k].ctrl_iter, b.robots[k].ctrl_iter);
    }
    for (std::size_t e = 0; e < a.edges.size(); ++e) ASSERT_EQ(a.edges[e].error, b.edges[e].error);
  }
}

TEST(RunData, UnknownDirectoryIsNamed) {
  const std::string err = ErrorOf("/nonexistent/formsim-run");
  EXPECT_NE(err.find("/nonexistent/formsim-run"), std::string::npos) << err;
  EXPECT_NE(err.find("no such run directory"), std::string::npos) << err;
}

TEST(RunData, AnotherFormatVersionIsRefusedNamingRunJson) {
  TempDir tmp("rundata_version");
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.1}), tmp.str(), 2);
  const std::string err = ErrorOf(tmp.str());
  EXPECT_NE(err.find(tmp / "run.json"), std::string::npos) << err;
  EXPECT_NE(err.find("format_version 2"), std::string::npos) << err;
}

TEST(RunData, SceneFromAnotherVersionIsRefusedNamingSceneJson) {
  TempDir tmp("rundata_scene_version");
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.1}), tmp.str());
  std::string scene = ReadFile(tmp / "scene.json");
  scene.replace(scene.find("\"format_version\": 1"), 19, "\"format_version\": 7");
  WriteFileAtomically(tmp / "scene.json", scene);
  const std::string err = ErrorOf(tmp.str());
  EXPECT_NE(err.find(tmp / "scene.json"), std::string::npos) << err;
}

TEST(RunData, MalformedTraceRowIsNamedWithItsLine) {
  TempDir tmp("rundata_bad_row");
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.1}), tmp.str());
  std::ofstream(tmp / "trace.csv", std::ios::app) << "1000,4.1,7,0,0,0,0,0,0,,,,,,,,,,,,,0,0,,,,,,,,\n";
  const std::string err = ErrorOf(tmp.str());
  EXPECT_NE(err.find(tmp / "trace.csv:"), std::string::npos) << err;
  EXPECT_NE(err.find("robot 7"), std::string::npos) << err;
}

TEST(RunData, MissingColumnIsNamed) {
  TempDir tmp("rundata_missing_col");
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 1, .duration_s = 0.1}), tmp.str());
  WriteFileAtomically(tmp / "trace.csv", "tick,t,robot,x,y\n0,0,0,1,2\n");
  const std::string err = ErrorOf(tmp.str());
  EXPECT_NE(err.find("missing column 'yaw'"), std::string::npos) << err;
}

TEST(RunData, InterruptedRunIsReadFromItsPartialFiles) {
  TempDir tmp("rundata_partial");
  testing::WriteRunDirectory(testing::MakeSyntheticRun({.robots = 3, .duration_s = 0.5}), tmp.str(), 1, "interrupted");
  std::filesystem::rename(tmp / "trace.csv", tmp / "trace.csv.partial");
  const RunData run = LoadRunDirectory(tmp.str());
  EXPECT_EQ(run.info.status, "interrupted");
  EXPECT_FALSE(run.samples.empty());
}

// ParseScene / ParseTrace / ParseFormation on text: the message of the InputError raised ("" if none).
template <typename F>
std::string TextErrorOf(F&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTwoRobotScene = R"({"format_version": 1, "robots": [{"id": 0}, {"id": 1}], "edges": [{"i": 0, "j": 1}]})";

TEST(RunDataText, InvalidSceneJsonHasLineAndColumn) {
  const std::string err = TextErrorOf([] { ParseScene("{\"format_version\": 1,\n \"robots\": [,]}", "scene.json"); });
  EXPECT_NE(err.find("scene.json:2:13: error: invalid JSON"), std::string::npos) << err;
}

TEST(RunDataText, NonListsAndOutOfRangeIntegersAreInputErrors) {
  // Before: an uncaught nlohmann type_error, and undefined behaviour converting 1e300 to int.
  EXPECT_NE(TextErrorOf([] { ParseScene(R"({"format_version": 1, "robots": {"id": 0}})", "s.json"); })
                .find("'robots' must be a list"), std::string::npos);
  EXPECT_NE(TextErrorOf([] { ParseScene(R"({"format_version": 1, "robots": [{"id": 1e300}]})", "s.json"); })
                .find("'id' must be an integer that fits in an int [robots[0].id]"), std::string::npos);
  EXPECT_NE(TextErrorOf([] { ParseScene(R"({"format_version": 2})", "s.json"); }).find("[format_version]"),
            std::string::npos);
}

TEST(RunDataText, TraceRowsAreCheckedWithTheirLines) {
  const Scene scene = ParseScene(kTwoRobotScene, "scene.json");
  const std::string header = "tick,t,robot,x,y,yaw,nash_iter\n";
  auto err = [&](const std::string& rows) { return TextErrorOf([&] { ParseTrace(header + rows, "trace.csv", scene); }); };
  EXPECT_EQ(err("0,0,0,1,2,3,4\n0,0,1,1,2,3,\n"), "");
  EXPECT_NE(err("0,0,0,1,2,3,1e300\n0,0,1,1,2,3,\n").find("trace.csv:2: error: not an integer: '1e300'"), std::string::npos);
  EXPECT_NE(err("0,0,0,1,2,3,4\n0,0,0,1,2,3,4\n").find("trace.csv:3: error: a second row for robot 0 at tick 0"),
            std::string::npos);
  EXPECT_NE(err("0,0,0,1,2,3,4\n").find("trace.csv:2: error: tick 0 has no row for robot 1"), std::string::npos);
  EXPECT_NE(err("").find("trace.csv:1: error: no rows after the header"), std::string::npos);
  // A header with no newline after it (a file cut after its first line) read one past the text (fuzz_run_data).
  EXPECT_NE(TextErrorOf([&] { ParseTrace("tick,t,robot,x,y,yaw", "trace.csv", scene); })
                .find("trace.csv:1: error: no rows after the header"), std::string::npos);
  // A NaN position is a value (a run that went wrong), not a missing row.
  EXPECT_EQ(err("0,0,0,nan,2,3,4\n0,0,1,1,2,3,\n"), "");
}

// A column named twice made the header one wider than the column map; rows as wide as the map passed the
// width check and the last column's index read past them (heap-buffer-overflow, fuzz_run_data).
TEST(RunDataText, ColumnNamedTwiceIsRefused) {
  const Scene scene = ParseScene(kTwoRobotScene, "scene.json");
  const std::string err = TextErrorOf(
      [&] { ParseTrace("tick,t,robot,x,y,y,nash_iter\n0,0,0,1,2,3\n0,0,1,1,2,3\n", "trace.csv", scene); });
  EXPECT_NE(err.find("trace.csv:1: error: column 'y' is named twice in the header"), std::string::npos) << err;
  const std::vector<TickSample> samples = ParseTrace("tick,t,robot,x,y,yaw\n5,0,0,1,2,3\n5,0,1,1,2,3\n", "trace.csv", scene);
  std::vector<TickSample> copy = samples;
  EXPECT_NE(TextErrorOf([&] { ParseFormation("tick,edge,edge,error\n5,0,0.1\n", "f.csv", copy); })
                .find("f.csv:1: error: column 'edge' is named twice"), std::string::npos);
}

TEST(RunDataText, FormationRowsNeedTheirTickAndEdge) {
  const Scene scene = ParseScene(kTwoRobotScene, "scene.json");
  std::vector<TickSample> samples = ParseTrace("tick,t,robot,x,y,yaw\n5,0,0,1,2,3\n5,0,1,1,2,3\n", "trace.csv", scene);
  const std::string header = "tick,edge,s_ij,error\n";
  auto err = [&](const std::string& rows) { return TextErrorOf([&] { ParseFormation(header + rows, "f.csv", samples); }); };
  EXPECT_EQ(err("5,0,0.5,0.1\n"), "");
  EXPECT_EQ(samples[0].edges[0].s_ij, 0.5);
  EXPECT_NE(err("6,0,0.5,0.1\n").find("f.csv:2: error: tick 6 is not in trace.csv"), std::string::npos);
  EXPECT_NE(err("5,1,0.5,0.1\n").find("f.csv:2: error: edge 1 is not in scene.json"), std::string::npos);
}

}  // namespace
}  // namespace formsim::render
