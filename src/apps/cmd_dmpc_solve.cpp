// formsim dmpc-solve PROBLEM.json: one controller step offline (the Nash iteration, the exact fixed point
// and the centralized MPC), for debugging and for comparison with other implementations. Input and output
// formats: docs/controller.md; reader and writer: formsim/control/problem_io.hpp. Bad JSON or bad
// parameters -> InputError (exit code 2) naming the place.
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "formsim/control/problem_io.hpp"

namespace formsim::apps {
namespace {

int RunDmpcSolve(const std::string& path) {
  const control::DmpcProblemFile problem = control::ReadDmpcProblem(path);
  std::fputs(control::SolveDmpcProblemToJson(problem).c_str(), stdout);
  return kExitOk;
}

}  // namespace

void AddDmpcSolveCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("dmpc-solve", "One Nash DMPC controller step offline: PROBLEM.json in, JSON on stdout");
  auto path = std::make_shared<std::string>();
  cmd->add_option("problem", *path, "problem file (JSON: params and inputs, see docs/controller.md)")->required();
  cmd->callback([path, &ctx] { ctx.exit_code = RunDmpcSolve(*path); });
}

}  // namespace formsim::apps
