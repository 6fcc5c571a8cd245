// The table of controller types is the one list: worlds/README.md's and docs/controllers.md's tables of
// controller.type name exactly its rows in its order (with the default and the centralized ones marked as
// the table says), every row can be built or says why not, and the controller section's keys are checked
// against it (a type that is not in it, keys that belong to another type) with their places.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "formsim/runner/controller_registry.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::runner {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first cell of each row of the markdown table whose header row starts with `header`.
std::vector<std::string> FirstColumn(const std::string& text, const std::string& header, std::vector<std::string>* lines = nullptr) {
  std::vector<std::string> out;
  auto at = text.find("\n" + header);
  if (at == std::string::npos) return out;
  std::istringstream in(text.substr(at + 1));
  std::string line;
  std::getline(in, line);  // header
  std::getline(in, line);  // |---|
  while (std::getline(in, line) && line.rfind("| `", 0) == 0) {
    const auto q = line.find('`', 3);
    out.push_back(line.substr(3, q - 3));
    if (lines) lines->push_back(line);
  }
  return out;
}

std::vector<std::string> RegistryNames() {
  std::vector<std::string> v;
  for (const ControllerTypeDef& t : ControllerTypes()) v.emplace_back(t.name);
  return v;
}

TEST(ControllerRegistry, TheDocsTablesListItsTypesInItsOrder) {
  const fs::path src = FORMSIM_SOURCE_DIR;
  std::vector<std::string> readme_lines, docs_lines;
  EXPECT_EQ(FirstColumn(Read(src / "worlds" / "README.md"), "| `type` | what | its keys |", &readme_lines), RegistryNames());
  EXPECT_EQ(FirstColumn(Read(src / "docs" / "controllers.md"), "| `controller.type` |", &docs_lines), RegistryNames());
  // "(default)" marks the ControllerSpec default in both; docs/controllers.md's last column says "yes" for
  // the centralized ones.
  const std::string def = scenario::ControllerSpec{}.type;
  for (const auto* lines : {&readme_lines, &docs_lines})
    for (const std::string& line : *lines)
      EXPECT_EQ(line.find("(default)") != std::string::npos, line.rfind("| `" + def + "`", 0) == 0) << line;
  ASSERT_EQ(docs_lines.size(), ControllerTypes().size());
  for (std::size_t k = 0; k < docs_lines.size(); ++k) {
    const std::string& l = docs_lines[k];
    const std::string last = l.substr(l.rfind('|', l.size() - 2) + 1);
    EXPECT_EQ(last.find("yes") != std::string::npos, ControllerTypes()[k].centralized) << l;
  }
}

TEST(ControllerRegistry, EveryRowCanBeBuiltAndNamesAreUnique) {
  for (const ControllerTypeDef& t : ControllerTypes()) {
    EXPECT_NE(t.make, nullptr) << t.name;
    EXPECT_EQ(FindControllerType(t.name), &t) << t.name;
    EXPECT_TRUE(t.door == ControllerDoor::kBuiltIn || t.takes_params) << t.name << ": a user's controller gets its params";
  }
  EXPECT_EQ(FindControllerType("mujoco"), nullptr);
}

// Errors of a paper world with its controller section changed, from Prepare.
std::string PrepareError(const std::string& controller) {
  const fs::path src = FORMSIM_SOURCE_DIR;
  std::string text = Read(src / "worlds" / "paper_three_robots.yaml");
  for (auto p = text.find("../models/"); p != std::string::npos; p = text.find("../models/"))
    text.replace(p, 10, (src / "models").string() + "/");
  const auto at = text.find("\ncontroller:\n");
  text.insert(at + 13, controller);
  const fs::path file = fs::temp_directory_path() / ("registry_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << text;
  std::string what;
  try {
    Prepare(file.string());
  } catch (const InputError& e) {
    what = e.what();
  }
  fs::remove(file);
  return what;
}

TEST(ControllerRegistry, TheSectionsKeysAreCheckedAgainstTheType) {
  std::string e = PrepareError("  type: mujoco\n");
  EXPECT_NE(e.find(":22:9: error: 'type' = 'mujoco' is not one of: nash_dmpc, centralized_mpc, consensus, leader_follower, plugin, python"),
            std::string::npos) << e;
  e = PrepareError("  library: ./x.so\n");
  EXPECT_NE(e.find(":22:12: error: 'library' belongs to controller type 'plugin'"), std::string::npos) << e;
  e = PrepareError("  class: m:C\n");
  EXPECT_NE(e.find(":22:10: error: 'class' belongs to controller type 'python'"), std::string::npos) << e;
  e = PrepareError("  params: {k: 1}\n");
  EXPECT_NE(e.find(":22:11: error: controller type 'nash_dmpc' takes no 'params'"), std::string::npos) << e;
  e = PrepareError("  type: plugin\n");
  EXPECT_NE(e.find("controller type 'plugin' needs 'library'"), std::string::npos) << e;
  e = PrepareError("  type: python\n");
  EXPECT_NE(e.find("controller type 'python' needs 'class'"), std::string::npos) << e;
}

}  // namespace
}  // namespace formsim::runner
