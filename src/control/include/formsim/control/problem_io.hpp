// The offline DMPC problem file of `formsim dmpc-solve` (docs/controller.md section 4): its reader
// (JSON text -> params and inputs, every problem an InputError naming the file and key) and its writer
// (one controller step solved three ways -> the JSON report, doubles printed with %.17g; with
// params.constraints also the local QPs' statuses and active sets).
#pragma once
#include <Eigen/Core>

#include <string>
#include <vector>

#include "formsim/control/params.hpp"

namespace formsim::control {

// One controller step to solve: the parameters and the inputs of every robot.
struct DmpcProblemFile {
  DmpcParams params;
  std::vector<Eigen::Vector3d> x;  // error states [x_e, y_e, alpha_e] per robot [m, m, rad]
  std::vector<double> s;           // arc positions per robot [m]
  Eigen::VectorXd U0;              // Nash warm start, N * 2M (zero unless inputs.U0 is given)
  std::vector<Twist2> previous;    // inputs.previous: the previous command per robot (N), or empty
};

// Parses problem JSON `text`; `file` names it in errors. Throws InputError: "file:line:col: error:
// invalid JSON ..." for a syntax error, else one "file: error: ... [key]" diagnostic per problem
// (ValidateParams included, keys prefixed with "params."). A valid result is safe to hand to DmpcProblem.
DmpcProblemFile ParseDmpcProblem(const std::string& text, const std::string& file);

// Reads and parses `path` (an unreadable file is an InputError naming it).
DmpcProblemFile ReadDmpcProblem(const std::string& path);

// Solves the step with the Nash iteration (from U0), the exact fixed point and the centralized MPC and
// returns the report (docs/controller.md section 4), a JSON object ending in a newline.
std::string SolveDmpcProblemToJson(const DmpcProblemFile& problem);

}  // namespace formsim::control
