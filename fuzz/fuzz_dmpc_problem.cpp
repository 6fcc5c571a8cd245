// libFuzzer harness: a `formsim dmpc-solve` problem file through its reader (control::ParseDmpcProblem);
// a small valid problem is also solved and its report must be valid JSON.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "formsim/control/problem_io.hpp"
#include "fuzz_check.hpp"

namespace {

// Problems solved after parsing: a few robots and short horizons keep one input well under a second.
constexpr int kMaxSolvedRobots = 8;
constexpr int kMaxSolvedHorizon = 12;  // [steps]
constexpr int kMaxSolvedRounds = 2000;

void SolveSmall(const formsim::control::DmpcProblemFile& problem) {
  const auto& p = problem.params;
  if (p.N > kMaxSolvedRobots || p.P > kMaxSolvedHorizon || p.max_iter > kMaxSolvedRounds) return;
  const std::string report = formsim::control::SolveDmpcProblemToJson(problem);
  if (!nlohmann::json::accept(report)) {
    std::fprintf(stderr, "fuzz: the dmpc-solve report is not JSON:\n%s\n", report.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spdlog::set_level(spdlog::level::off);
  try {
    SolveSmall(formsim::control::ParseDmpcProblem(formsim::fuzz::AsText(data, size), "fuzz_problem.json"));
  } catch (const formsim::InputError& e) {
    formsim::fuzz::CheckInputError(e);
  }
  return 0;
}
