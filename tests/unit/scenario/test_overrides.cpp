// World overrides (--set / --seed / `extends:` + `set:`): values land where the dotted key says, the
// schema still validates them, problems are reported at the override, and a world without overrides is
// read exactly as before (its text, and so its hash and world.yaml copy, unchanged).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "formsim/core/atomic_file.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::scenario {
namespace {

namespace fs = std::filesystem;
const fs::path kPaper = fs::path(FORMSIM_SOURCE_DIR) / "worlds" / "paper_three_robots.yaml";

Override Set(const std::string& text) { return ParseOverride(text, {"--set " + text, 0, 0, ""}); }

// The message of the InputError `f` throws ("" if none).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(Overrides, WithoutOverridesTheWorldIsReadAsBefore) {
  const Scenario sc = LoadScenario(kPaper.string());
  EXPECT_EQ(sc.text, ReadFile(kPaper.string()));
  EXPECT_TRUE(sc.base_file.empty());
  EXPECT_TRUE(sc.overrides.empty());
}

TEST(Overrides, ValuesLandAtTheirKeysAndAreRecorded) {
  const Scenario base = LoadScenario(kPaper.string());
  const Scenario sc = LoadScenario(kPaper.string(), {Set("comms.loss=0.2"), Set("robots[1].path_radius=1.25"),
                                                     Set("seed=7"), Set("controller.max_iter=50")});
  EXPECT_TRUE(sc.comms.enabled);
  EXPECT_EQ(sc.comms.loss, 0.2);
  EXPECT_EQ(sc.robots[1].path_radius, 1.25);
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_EQ(sc.controller.max_iter, 50);
  // Untouched keys keep the base world's values, relative paths resolve from the base world's folder.
  EXPECT_EQ(sc.robots[0].path_radius, base.robots[0].path_radius);
  EXPECT_EQ(sc.robots[2].urdf, base.robots[2].urdf);
  EXPECT_EQ(sc.duration, base.duration);
  EXPECT_EQ(sc.name, base.name);
  ASSERT_EQ(sc.overrides.size(), 4u);
  EXPECT_EQ(sc.overrides[0].key, "comms.loss");
  EXPECT_EQ(sc.base_file, kPaper.string());
  // The resolved document is what world.yaml holds: loading it back gives the same values.
  EXPECT_EQ(sc.text.rfind("# formsim resolved world: ", 0), 0u) << sc.text.substr(0, 80);
  EXPECT_NE(sc.text.find("#   robots[1].path_radius = 1.25\n"), std::string::npos) << sc.text.substr(0, 400);
  const Scenario again = ParseScenario(sc.text, kPaper.string());
  EXPECT_EQ(again.comms.loss, 0.2);
  EXPECT_EQ(again.robots[1].path_radius, 1.25);
  EXPECT_EQ(again.seed, 7u);
}

TEST(Overrides, LaterOverridesWinAndMappingsReplaceWholeSections) {
  const Scenario sc = LoadScenario(kPaper.string(), {Set("comms={loss: 0.1, latency: 0.01}"), Set("comms.loss=0.3")});
  EXPECT_EQ(sc.comms.loss, 0.3);
  EXPECT_EQ(sc.comms.latency, 0.01);
}

TEST(Overrides, MalformedFlagsAreRefusedWithTheirPlace) {
  EXPECT_NE(ErrorOf([] { Set("comms.loss"); }).find("--set comms.loss: error: expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(ErrorOf([] { Set("comms..loss=1"); }).find("expected a key name at character 7"), std::string::npos);
  EXPECT_NE(ErrorOf([] { Set("robots[x].start.yaw=1"); }).find("expected a list index [N]"), std::string::npos);
  EXPECT_NE(ErrorOf([] { Set("comms.loss=[0.1"); }).find("is not valid YAML"), std::string::npos);
}

TEST(Overrides, PathsThatDoNotFitTheWorldNameTheOverride) {
  const std::string range = ErrorOf([] { LoadScenario(kPaper.string(), {Set("robots[3].path_radius=1")}); });
  EXPECT_NE(range.find("--set robots[3].path_radius=1: error: cannot set 'robots[3].path_radius': 'robots' has 3 entries (indices 0..2)"),
            std::string::npos) << range;
  const std::string not_list = ErrorOf([] { LoadScenario(kPaper.string(), {Set("controller[0]=1")}); });
  EXPECT_NE(not_list.find("'controller' is a mapping, not a list"), std::string::npos) << not_list;
  const std::string not_map = ErrorOf([] { LoadScenario(kPaper.string(), {Set("seed.x=1")}); });
  EXPECT_NE(not_map.find("'seed' is a value, not a mapping"), std::string::npos) << not_map;
}

TEST(Overrides, SchemaErrorsInOverriddenValuesPointAtTheOverride) {
  const std::string bad = ErrorOf([] { LoadScenario(kPaper.string(), {Set("comms.loss=abc")}); });
  EXPECT_EQ(bad.rfind("--set comms.loss=abc: error: ", 0), 0u) << bad;
  EXPECT_NE(bad.find("[comms.loss]"), std::string::npos) << bad;
  const std::string typo = ErrorOf([] { LoadScenario(kPaper.string(), {Set("comms.los=0.1")}); });
  EXPECT_EQ(typo.rfind("--set comms.los=0.1: error: ", 0), 0u) << typo;
  EXPECT_NE(typo.find("loss"), std::string::npos) << typo;  // the suggestion
  const std::string seed = ErrorOf([] { LoadScenario(kPaper.string(), {Set("seed=-1")}); });
  EXPECT_EQ(seed.rfind("--set seed=-1: error: ", 0), 0u) << seed;
}

TEST(Overrides, AnExtendingWorldResolvesPathsFromItsBase) {
  test_support::ScratchDir dir;
  const fs::path rel = fs::relative(kPaper, dir.path());
  WriteText(dir.path() / "run7.yaml", "extends: " + rel.string() + "\nset:\n  comms.loss: 0.2\n  seed: 7\n");
  const Scenario sc = LoadScenario((dir.path() / "run7.yaml").string());
  const Scenario direct = LoadScenario(kPaper.string(), {Set("comms.loss=0.2"), Set("seed=7")});
  EXPECT_EQ(sc.comms.loss, 0.2);
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_EQ(fs::weakly_canonical(sc.robots[0].urdf), fs::weakly_canonical(direct.robots[0].urdf));
  EXPECT_EQ(sc.file, (dir.path() / "run7.yaml").string());
  EXPECT_EQ(fs::weakly_canonical(sc.base_file), fs::weakly_canonical(kPaper));
  EXPECT_EQ(sc.name, direct.name);  // the base world names itself
  // Command-line overrides apply after the file's own `set:`.
  EXPECT_EQ(LoadScenario((dir.path() / "run7.yaml").string(), {Set("seed=9")}).seed, 9u);
  // A schema error in a `set:` entry is reported at that entry's line.
  WriteText(dir.path() / "bad.yaml", "extends: " + rel.string() + "\nset:\n  comms.loss: 2.5\n");
  const std::string bad = ErrorOf([&] { LoadScenario((dir.path() / "bad.yaml").string()); });
  EXPECT_EQ(bad.rfind((dir.path() / "bad.yaml").string() + ":3:3: error: ", 0), 0u) << bad;
}

TEST(Overrides, ExtendsChainsAreCheckedForCyclesMissingFilesAndStrayKeys) {
  test_support::ScratchDir dir;
  WriteText(dir.path() / "a.yaml", "extends: b.yaml\n");
  WriteText(dir.path() / "b.yaml", "extends: a.yaml\n");
  EXPECT_NE(ErrorOf([&] { LoadScenario((dir.path() / "a.yaml").string()); }).find("a cycle"), std::string::npos);
  WriteText(dir.path() / "c.yaml", "extends: missing.yaml\n");
  const std::string missing = ErrorOf([&] { LoadScenario((dir.path() / "c.yaml").string()); });
  EXPECT_NE(missing.find("c.yaml:1:10: error: cannot read the base world"), std::string::npos) << missing;
  WriteText(dir.path() / "d.yaml", "extends: " + fs::relative(kPaper, dir.path()).string() + "\nduration: 3\n");
  const std::string stray = ErrorOf([&] { LoadScenario((dir.path() / "d.yaml").string()); });
  EXPECT_NE(stray.find("d.yaml:2:1: error: "), std::string::npos) << stray;
  EXPECT_NE(stray.find("duration"), std::string::npos) << stray;
}

}  // namespace
}  // namespace formsim::scenario
