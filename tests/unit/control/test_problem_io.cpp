// The dmpc-solve problem reader (control::ParseDmpcProblem): the committed problem read field by field,
// integers that do not fit refused by key, and sizes that would allocate without bound refused before
// anything is allocated.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "formsim/control/problem_io.hpp"

namespace formsim::control {
namespace {

const std::string kProblemPath = std::string(FORMSIM_SOURCE_DIR) + "/tests/unit/control/data/paper_step0.json";
const std::string kConstrainedPath =
    std::string(FORMSIM_SOURCE_DIR) + "/tests/unit/control/data/paper_step0_constrained.json";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The message of the InputError `text` raises ("" if none).
std::string ErrorOf(const std::string& text) {
  try {
    ParseDmpcProblem(text, "p.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A one-robot problem with N, P and M as given (JSON number text).
std::string OneRobot(const std::string& n, const std::string& p, const std::string& m) {
  return R"({"params": {"N": )" + n + R"(, "radii": [1], "R_base": 1, "omega_r": 1, "T": 0.1, "P": )" + p +
         R"(, "M": )" + m + R"(, "Q": [[[1,0,0],[0,1,0],[0,0,1]]], "S": [[[1,0],[0,1]]], "W": [[0]], "sR": [[0]]},
             "inputs": {"x": [[0, 0, 0]], "s": [0]}})";
}

TEST(DmpcProblemFile, ReadsTheCommittedProblem) {
  const DmpcProblemFile pr = ParseDmpcProblem(ReadText(kProblemPath), kProblemPath);
  EXPECT_EQ(pr.params.N, 3);
  EXPECT_EQ(pr.params.radii, (std::vector<double>{2.0, 1.0, 2.0}));
  EXPECT_EQ(pr.params.P, 3);
  EXPECT_EQ(pr.params.M, 1);
  EXPECT_EQ(pr.params.couplings.size(), 4u);  // chain 0-1-2, both directions
  ASSERT_EQ(pr.x.size(), 3u);
  EXPECT_EQ(pr.x[2](2), -0.25);
  EXPECT_EQ(pr.s, (std::vector<double>{0.30000000000000004, 0.0, -2.0}));
  EXPECT_EQ(pr.U0.size(), 6);
  EXPECT_EQ(pr.U0.squaredNorm(), 0.0);
}

TEST(DmpcProblemFile, OneRobotProblemIsValid) { EXPECT_EQ(ErrorOf(OneRobot("1", "2", "1")), ""); }

TEST(DmpcProblemFile, IntegerThatDoesNotFitIsRefusedByKey) {
  // 2^32 + 1 wrapped to 1 before: a valid-looking N.
  const std::string err = ErrorOf(OneRobot("4294967297", "2", "1"));
  EXPECT_NE(err.find("params.N must be an integer between"), std::string::npos) << err;
  EXPECT_NE(ErrorOf(OneRobot("1", "18446744073709551615", "1")).find("[params.P]"), std::string::npos);
}

TEST(DmpcProblemFile, HugeHorizonIsRefusedWithoutAllocating) {
  // M = P = 2^31 - 1 would have asked for a 32 GiB warm start (and overflowed N * 2M).
  const std::string err = ErrorOf(OneRobot("1", "2147483647", "2147483647"));
  EXPECT_NE(err.find("prediction horizon P must be at most 1000 steps"), std::string::npos) << err;
}

TEST(DmpcProblemFile, HugeRobotCountIsRefusedWithoutAllocating) {
  const std::string err = ErrorOf(OneRobot("2000000000", "2", "1"));
  EXPECT_NE(err.find("params.radii must be an array of 2000000000 numbers"), std::string::npos) << err;
}

TEST(DmpcProblemFile, SyntaxErrorHasLineAndColumn) {
  EXPECT_NE(ErrorOf("{\n  \"params\": [1,,2]\n}").find("p.json:2:16: error: invalid JSON"), std::string::npos)
      << ErrorOf("{\n  \"params\": [1,,2]\n}");
}

TEST(DmpcProblemFile, NumberOverflowIsAnInputErrorAtTheNumber) {
  // Found by fuzz_dmpc_problem's sibling fuzz_run_data: nlohmann throws out_of_range (not parse_error), uncaught before.
  const std::string err = ErrorOf(R"({"params": {"N": 1e999}})");
  EXPECT_NE(err.find("p.json:1:18: error: invalid JSON"), std::string::npos) << err;
  EXPECT_NE(err.find("number overflow"), std::string::npos) << err;
}

TEST(DmpcProblemFile, ReadsConstraintsAndPreviousCommands) {
  const DmpcProblemFile pr = ParseDmpcProblem(ReadText(kConstrainedPath), kConstrainedPath);
  ASSERT_EQ(pr.params.constraints.size(), 3u);  // one object applies to every robot
  for (const InputConstraints& c : pr.params.constraints) {
    EXPECT_EQ(c.v_min, 0.0);
    EXPECT_EQ(c.v_max, 3.4);
    EXPECT_EQ(c.wheel_speed_max, 66.0);
    EXPECT_EQ(c.accel_omega, 3.0);
    EXPECT_EQ(c.omega_max, InputConstraints::kNone);  // absent = no limit
  }
  ASSERT_EQ(pr.previous.size(), 3u);
  EXPECT_EQ(pr.previous[0].v, 3.0);
  EXPECT_EQ(pr.previous[1].v, 1.5);
  EXPECT_EQ(pr.previous[2].omega, 1.5);
  const std::string out = SolveDmpcProblemToJson(pr);
  EXPECT_NE(out.find("\"qp\": ["), std::string::npos) << out;
  EXPECT_NE(out.find("right_wheel_max[0]"), std::string::npos) << out;  // docs/controller.md's example
}

TEST(DmpcProblemFile, UnconstrainedReportHasNoQpFields) {
  const std::string out = SolveDmpcProblemToJson(ParseDmpcProblem(ReadText(kProblemPath), kProblemPath));
  EXPECT_EQ(out.find("\"qp"), std::string::npos) << out;
}

TEST(DmpcProblemFile, BadConstraintsAreRefusedByKey) {
  std::string text = OneRobot("1", "2", "1");
  const std::string params = R"("params": {)";
  auto with = [&](const std::string& c) {
    std::string t = text;
    t.insert(t.find(params) + params.size(), c + ", ");
    return ErrorOf(t);
  };
  EXPECT_NE(with(R"("constraints": {"v_maxx": 1})").find("unknown key 'v_maxx' in params.constraints"), std::string::npos);
  EXPECT_NE(with(R"("constraints": {"v_max": "fast"})").find("params.constraints.v_max must be a number"),
            std::string::npos);
  EXPECT_NE(with(R"("constraints": [{}, {}])").find("params.constraints must be an object or an array of 1 objects"),
            std::string::npos);
  EXPECT_NE(with(R"("constraints": [3])").find("params.constraints[0] must be an object"), std::string::npos);
}

TEST(DmpcProblemFile, ConstraintsWithAHugeRobotCountAllocateNothing) {
  // One constraints object for N = 2e9 robots would have been copied 2e9 times (144 GB) before the
  // radii count was checked.
  std::string text = OneRobot("2000000000", "2", "1");
  const std::string params = R"("params": {)";
  text.insert(text.find(params) + params.size(), R"("constraints": {"v_max": 1}, )");
  const std::string err = ErrorOf(text);
  EXPECT_NE(err.find("params.radii must be an array of 2000000000 numbers"), std::string::npos) << err;
}

TEST(DmpcProblemFile, PreviousCommandsOfTheWrongShapeAreRefused) {
  std::string text = OneRobot("1", "2", "1");
  text.insert(text.find(R"("inputs": {)") + 11, R"("previous": [[1, 2, 3]], )");
  EXPECT_NE(ErrorOf(text).find("inputs.previous[0] must be an array of 2 numbers"), std::string::npos) << ErrorOf(text);
}

}  // namespace
}  // namespace formsim::control
