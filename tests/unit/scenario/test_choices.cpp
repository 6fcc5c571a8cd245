// The world's choices are one table each (scenario.hpp): the parser takes exactly its names, refuses any
// other with the list, ToString gives the name back, and worlds/README.md documents the same names and the
// same default - so adding a value to a table without documenting it fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario {
namespace {

std::string ReadmeText() {
  std::ifstream in(std::string(FORMSIM_SOURCE_DIR) + "/worlds/README.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The names in the second column of the keys-table row of `key` ("| `key` | `a` \| `b` | unit | `def` | ...").
struct Row {
  std::vector<std::string> names;
  std::string def;
};
Row TableRow(const std::string& text, const std::string& key) {
  const std::string start = "| `" + key + "` |";
  const auto at = text.find("\n" + start);
  if (at == std::string::npos) return {};
  const std::string line = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  Row row;
  if (cells.size() < 4) return row;
  for (std::size_t p = cells[1].find('`'); p != std::string::npos; p = cells[1].find('`', p + 1)) {
    const auto q = cells[1].find('`', p + 1);
    row.names.push_back(cells[1].substr(p + 1, q - p - 1));
    p = q;
  }
  const auto p = cells[3].find('`');
  if (p != std::string::npos) row.def = cells[3].substr(p + 1, cells[3].find('`', p + 1) - p - 1);
  return row;
}

template <class E, std::size_t N>
std::vector<std::string> Names(const std::array<Choice<E>, N>& table) {
  std::vector<std::string> v;
  for (const auto& c : table) v.emplace_back(c.name);
  return v;
}

TEST(Choices, TheKeysTableListsEachTablesNamesAndDefault) {
  const std::string text = ReadmeText();
  ASSERT_FALSE(text.empty());
  const Scenario def;
  const auto check = [&](const std::string& key, const std::vector<std::string>& names, const char* d) {
    const Row row = TableRow(text, key);
    EXPECT_EQ(row.names, names) << "worlds/README.md's row of '" << key << "'";
    EXPECT_EQ(row.def, d) << "worlds/README.md's default of '" << key << "'";
  };
  check("solver", Names(kSolverNames), ToString(def.physics.solver));
  check("virtual_vehicle", Names(kVirtualVehicleNames), ToString(def.formation.virtual_vehicle));
  check("tail", Names(kTailNames), ToString(def.controller.tail));
  check("arc_progress", Names(kArcProgressNames), ToString(def.controller.arc_progress));
  // plant, estimator and render.camera are described in prose: every name appears there in code, as
  // `name` or `key: name`.
  const auto in_prose = [&](const std::string& key, const std::vector<std::string>& names) {
    for (const auto& n : names)
      EXPECT_TRUE(text.find("`" + n + "`") != std::string::npos || text.find("`" + key + ": " + n + "`") != std::string::npos)
          << "worlds/README.md does not name " << key << " '" << n << "'";
  };
  in_prose("plant", Names(kPlantNames));
  in_prose("estimator", Names(kEstimatorNames));
  in_prose("camera", Names(kCameraNames));
  in_prose("kind", Names(kObstacleKindNames));  // obstacles[].kind (the paths' `kind` row comes first)
  // An event's side and sensor (the events actions table): each name in code.
  in_prose("side", Names(kWheelSideNames));
  in_prose("sensor", Names(kSensorKindNames));
}

const std::string kUrdf = std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf";
std::string World(const std::string& extra) {
  return "duration: 1.0\n" + extra + "robots:\n  - {name: a, urdf: " + kUrdf +
         ", start: {x: 0, y: 0, yaw: 0}, command: {type: twist, segments: [{until: 1.0, v: 0.1}]}}\n";
}

TEST(Choices, TheParserTakesEachNameAndRefusesOthersNamingThem) {
  for (const auto& c : kPlantNames) EXPECT_EQ(ParseScenario(World("plant: " + std::string(c.name) + "\n"), "w.yaml").plant, c.value);
  for (const auto& c : kSolverNames)
    EXPECT_EQ(ParseScenario(World("physics: {solver: " + std::string(c.name) + "}\n"), "w.yaml").physics.solver, c.value);
  for (const auto& c : kEstimatorNames)
    EXPECT_EQ(ParseScenario(World("estimator: " + std::string(c.name) + "\n"), "w.yaml").estimator, c.value);
  for (const auto& c : kCameraNames)
    EXPECT_EQ(*ParseScenario(World("render: {camera: " + std::string(c.name) + "}\n"), "w.yaml").render.camera, c.value);
  for (const auto& c : kWheelSideNames) {
    const Scenario sc = ParseScenario(World("events:\n  - {at: 0.5, motor_off: {robot: a, side: " + std::string(c.name) + "}}\n"), "w.yaml");
    EXPECT_EQ(std::get<MotorOff>(sc.events.at(0).action).side, c.value);
    EXPECT_STREQ(ToString(c.value), c.name);
  }
  for (const auto& c : kSensorKindNames) EXPECT_STREQ(ToString(c.value), c.name);  // parsed in test_events (needs an EKF world)
  try {
    ParseScenario(World("events:\n  - {at: 0.5, motor_off: {robot: a, side: middle}}\n"), "w.yaml");
    FAIL() << "side: middle was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'side' = 'middle' is not one of: both, left, right"), std::string::npos) << e.what();
  }
  try {
    ParseScenario(World("plant: mujoco\n"), "w.yaml");
    FAIL() << "plant: mujoco was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("w.yaml:2:8"), std::string::npos) << what;
    EXPECT_NE(what.find("'plant' = 'mujoco' is not one of: bullet, unicycle"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace formsim::scenario
