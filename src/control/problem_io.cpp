// Reader and writer of the `formsim dmpc-solve` problem file (docs/controller.md section 4). The reader
// reports every problem at once, each named by its key; the writer prints doubles with %.17g so a value
// read back equals the library's to the last bit.
#include "formsim/control/problem_io.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "formsim/control/error_state.hpp"
#include "formsim/control/nash.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/text_location.hpp"

namespace formsim::control {
namespace {

using nlohmann::json;

std::string Index(const std::string& key, std::size_t k) { return key + "[" + std::to_string(k) + "]"; }

// Typed access to the parsed document; every problem goes to `d` with its key.
class Reader {
 public:
  Reader(std::string file, Diagnostics& d) : file_(std::move(file)), d_(d) {}
  void Error(const std::string& key, const std::string& msg) { d_.Error({file_, 0, 0, key}, msg); }

  const json* Get(const json& obj, const std::string& parent, const char* name, bool required) {
    const std::string key = parent + "." + name;
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(name);
    if (it == obj.end()) {
      if (required) Error(key, "missing key '" + key + "'");
      return nullptr;
    }
    return &*it;
  }
  bool Number(const json* v, const std::string& key, double* out) {
    if (!v) return false;
    if (!v->is_number()) { Error(key, key + " must be a number"); return false; }
    *out = v->get<double>();
    return true;
  }
  // An integer that fits in int (a larger one is an error, never a silent wrap).
  bool Int(const json* v, const std::string& key, int* out) {
    if (!v) return false;
    constexpr auto kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
    const bool in_range = v->is_number_unsigned() ? v->get<std::uint64_t>() <= static_cast<std::uint64_t>(kMax)
                          : v->is_number_integer() ? v->get<std::int64_t>() >= kMin && v->get<std::int64_t>() <= kMax
                                                   : false;
    if (!v->is_number_integer()) { Error(key, key + " must be an integer"); return false; }
    if (!in_range) {
      Error(key, key + " must be an integer between " + std::to_string(kMin) + " and " + std::to_string(kMax));
      return false;
    }
    *out = static_cast<int>(v->get<std::int64_t>());
    return true;
  }
  // A rows x cols matrix of numbers (rows = -1: any).
  bool Matrix(const json* v, const std::string& key, int rows, int cols, Eigen::MatrixXd* out) {
    if (!v) return false;
    if (!v->is_array() || (rows >= 0 && static_cast<int>(v->size()) != rows)) {
      Error(key, key + " must be an array of " + std::to_string(rows) + " rows");
      return false;
    }
    out->resize(static_cast<Eigen::Index>(v->size()), cols);
    bool ok = true;
    for (std::size_t r = 0; r < v->size(); ++r) ok = Row((*v)[r], Index(key, r), cols, *out, static_cast<Eigen::Index>(r)) && ok;
    return ok;
  }
  bool Vector(const json* v, const std::string& key, int n, std::vector<double>* out) {
    if (!v) return false;
    if (!v->is_array() || static_cast<int>(v->size()) != n) {
      Error(key, key + " must be an array of " + std::to_string(n) + " numbers");
      return false;
    }
    out->clear();
    for (std::size_t k = 0; k < v->size(); ++k) {
      if (!(*v)[k].is_number()) {
        Error(Index(key, k), Index(key, k) + " must be a number");
        return false;
      }
      out->push_back((*v)[k].get<double>());
    }
    return true;
  }

 private:
  // Row `r` of `out` from the array `row` of `cols` numbers.
  bool Row(const json& row, const std::string& rk, int cols, Eigen::MatrixXd& out, Eigen::Index r) {
    if (!row.is_array() || static_cast<int>(row.size()) != cols) {
      Error(rk, rk + " must be an array of " + std::to_string(cols) + " numbers");
      return false;
    }
    bool ok = true;
    for (int c = 0; c < cols; ++c) {
      const json& cell = row[static_cast<std::size_t>(c)];
      if (!cell.is_number()) {
        Error(Index(rk, static_cast<std::size_t>(c)), Index(rk, static_cast<std::size_t>(c)) + " must be a number");
        ok = false;
      } else {
        out(r, c) = cell.get<double>();
      }
    }
    return ok;
  }

  std::string file_;
  Diagnostics& d_;
};

json ParseJson(const std::string& text, const std::string& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(LocationAtOffset(file, text, e.byte > 0 ? e.byte - 1 : 0), std::string("invalid JSON: ") + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond the range of double: nlohmann gives no position
    throw InputError(LocationAtOffset(file, text, OffsetOfOverflowingNumber(text)), std::string("invalid JSON: ") + e.what());
  }
}

// The scalar parameters (N first: every array's size depends on it). False when N is unusable.
bool ReadScalars(Reader& rd, const json& params, DmpcParams& p) {
  const std::string P = "params";
  bool have_n = rd.Int(rd.Get(params, P, "N", true), "params.N", &p.N);
  if (have_n && p.N < 1) { rd.Error("params.N", "params.N must be at least 1"); have_n = false; }
  rd.Number(rd.Get(params, P, "R_base", true), "params.R_base", &p.R_base);
  rd.Number(rd.Get(params, P, "omega_r", true), "params.omega_r", &p.omega_r);
  rd.Number(rd.Get(params, P, "T", true), "params.T", &p.T);
  rd.Int(rd.Get(params, P, "P", true), "params.P", &p.P);
  rd.Int(rd.Get(params, P, "M", true), "params.M", &p.M);
  rd.Number(rd.Get(params, P, "eps", false), "params.eps", &p.eps);
  rd.Int(rd.Get(params, P, "max_iter", false), "params.max_iter", &p.max_iter);
  if (const json* t = rd.Get(params, P, "tail", false)) {
    if (!t->is_string() || !ParseTail(t->get<std::string>(), &p.tail))
      rd.Error("params.tail", "params.tail must be \"hold\" or \"zero\"");
  }
  if (const json* a = rd.Get(params, P, "arc_progress", false)) {
    if (!a->is_string() || !ParseArcProgress(a->get<std::string>(), &p.arc_progress))
      rd.Error("params.arc_progress", "params.arc_progress must be \"omega\" or \"speed\"");
  }
  return have_n;
}

// params.Q or params.S: N square matrices of size `dim`.
template <typename Mat>
void ReadWeights(Reader& rd, const json& params, const char* name, int n, int dim, std::vector<Mat>& out) {
  const json* v = rd.Get(params, "params", name, true);
  const std::string key = std::string("params.") + name;
  if (!v) return;
  if (!v->is_array() || static_cast<int>(v->size()) != n) {
    rd.Error(key, key + " must be an array of " + std::to_string(n) + " matrices (" + std::to_string(dim) + "x" +
                      std::to_string(dim) + ")");
    return;
  }
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd m;
    if (rd.Matrix(&(*v)[static_cast<std::size_t>(i)], Index(key, static_cast<std::size_t>(i)), dim, dim, &m))
      out.emplace_back(m);
  }
}

// params.W and params.sR -> the coupling list, with the antisymmetry of sR checked where ValidateParams
// cannot (entries of pairs that are not coupled both ways).
void ReadCouplings(Reader& rd, const json& params, int n, DmpcParams& p) {
  Eigen::MatrixXd W, sR;
  const bool have_w = rd.Matrix(rd.Get(params, "params", "W", true), "params.W", n, n, &W);
  const bool have_sr = rd.Matrix(rd.Get(params, "params", "sR", true), "params.sR", n, n, &sR);
  if (!have_w || !have_sr) return;
  p.couplings = CouplingsFromDense(W, sR);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const bool both_coupled = W(i, j) != 0.0 && W(j, i) != 0.0;  // checked by ValidateParams
      if (!both_coupled && sR(i, j) != -sR(j, i))
        rd.Error("params.sR[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                 "s^R is not antisymmetric: sR[" + std::to_string(i) + "][" + std::to_string(j) + "] must be -sR[" +
                     std::to_string(j) + "][" + std::to_string(i) + "]");
    }
}

// inputs.x and inputs.s.
void ReadStates(Reader& rd, const json& inputs, DmpcProblemFile& pr) {
  const int n = pr.params.N;
  Eigen::MatrixXd X;
  if (rd.Matrix(rd.Get(inputs, "inputs", "x", true), "inputs.x", n, 3, &X))
    for (int i = 0; i < n; ++i) pr.x.emplace_back(X.row(i).transpose());
  rd.Vector(rd.Get(inputs, "inputs", "s", true), "inputs.s", n, &pr.s);
}

// The optional inputs.U0 (N x 2M, default zero), read when N and M are sane: M within the horizon limit
// and N no more than the robots params.radii lists (so a huge N or M in a small file allocates nothing).
bool SaneSizes(const DmpcParams& p) {
  return p.M >= 1 && p.M <= kMaxHorizonSteps && p.radii.size() == static_cast<std::size_t>(p.N);
}
void ReadWarmStart(Reader& rd, const json& inputs, DmpcProblemFile& pr) {
  const int n = pr.params.N, nu = 2 * pr.params.M;
  pr.U0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n) * nu);
  Eigen::MatrixXd U0;
  if (rd.Matrix(rd.Get(inputs, "inputs", "U0", false), "inputs.U0", n, nu, &U0))
    for (int i = 0; i < n; ++i) pr.U0.segment(static_cast<Eigen::Index>(i) * nu, nu) = U0.row(i).transpose();
}

// params.constraints (issue 11): one object for every robot, or an array of N. Keys as InputConstraints.
// Read only when params.radii has N entries, so a huge N in a small file allocates nothing.
InputConstraints ReadLimits(Reader& rd, const json& o, const std::string& key) {
  InputConstraints lim;
  if (!o.is_object()) {
    rd.Error(key, key + " must be an object");
    return lim;
  }
  static const char* const kKeys[] = {"v_min", "v_max", "omega_min", "omega_max", "wheel_speed_max",
                                      "wheel_radius", "track", "accel_v", "accel_omega"};
  for (const auto& [k, v] : o.items())
    if (std::find(std::begin(kKeys), std::end(kKeys), k) == std::end(kKeys))
      rd.Error(key + "." + k, "unknown key '" + k + "' in " + key);
  auto num = [&](const char* name, double* out) { rd.Number(rd.Get(o, key, name, false), key + "." + name, out); };
  num("v_min", &lim.v_min);
  num("v_max", &lim.v_max);
  num("omega_min", &lim.omega_min);
  num("omega_max", &lim.omega_max);
  num("wheel_speed_max", &lim.wheel_speed_max);
  num("wheel_radius", &lim.wheel_radius);
  num("track", &lim.track);
  num("accel_v", &lim.accel_v);
  num("accel_omega", &lim.accel_omega);
  return lim;
}
void ReadConstraints(Reader& rd, const json& params, DmpcParams& p) {
  const int n = p.N;
  const json* c = rd.Get(params, "params", "constraints", false);
  if (!c) return;
  if (!c->is_object() && !(c->is_array() && static_cast<int>(c->size()) == n)) {
    rd.Error("params.constraints", "params.constraints must be an object or an array of " + std::to_string(n) + " objects");
    return;
  }
  if (c->is_object()) {
    p.constraints.assign(static_cast<std::size_t>(n), ReadLimits(rd, *c, "params.constraints"));
    return;
  }
  for (std::size_t i = 0; i < c->size(); ++i) p.constraints.push_back(ReadLimits(rd, (*c)[i], Index("params.constraints", i)));
}

// The optional inputs.previous: N x [v, omega], the previous commands for the step-0 rate rows.
void ReadPrevious(Reader& rd, const json& inputs, DmpcProblemFile& pr) {
  Eigen::MatrixXd prev;
  if (rd.Matrix(rd.Get(inputs, "inputs", "previous", false), "inputs.previous", pr.params.N, 2, &prev))
    for (Eigen::Index i = 0; i < prev.rows(); ++i) pr.previous.push_back({prev(i, 0), prev(i, 1)});
}

// %.17g, and null for a non-finite value (JSON has no NaN or Inf).
std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
template <class Mat>
std::string Mat2(const Mat& m) {
  std::string out = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out += r ? ", [" : "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) out += (c ? ", " : "") + Num(m(r, c));
    out += "]";
  }
  return out + "]";
}
std::string Vec(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + Num(v[k]);
  return out + "]";
}
std::string PerRobot(const Eigen::VectorXd& U, int n, int nu) {
  Eigen::MatrixXd m(n, nu);
  for (int i = 0; i < n; ++i) m.row(i) = U.segment(static_cast<Eigen::Index>(i) * nu, nu).transpose();
  return Mat2(m);
}

// Per robot, its last local solve: {"constrained", "status", "iterations", "active_set": [row names], "relaxed"}.
std::string QpReport(const DmpcProblem& pb, const NashSolver& nash) {
  std::string out = "[";
  for (RobotId i = 0; i < pb.N(); ++i) {
    const LocalSolveInfo& q = nash.last_round()[static_cast<std::size_t>(i)];
    const LocalProblem& lp = pb.local(i);
    out += std::string(i ? ", " : "") + "{\"constrained\": " + (q.constrained ? "true" : "false") +
           ", \"status\": \"" + ToString(q.status) + "\", \"iterations\": " + std::to_string(q.iterations) +
           ", \"relaxed\": " + (q.relaxed ? "true" : "false") + ", \"active_set\": [";
    const auto act = lp.active_set();
    for (std::size_t k = 0; q.constrained && k < act.size(); ++k)
      out += std::string(k ? ", " : "") + "\"" + RowName(lp.constraint_rows()[static_cast<std::size_t>(act[k])]) + "\"";
    out += "]}";
  }
  return out + "]";
}

}  // namespace

DmpcProblemFile ParseDmpcProblem(const std::string& text, const std::string& file) {
  const json doc = ParseJson(text, file);
  Diagnostics d;
  Reader rd(file, d);
  if (!doc.is_object())
    d.Error({file, 1, 1, ""}, "the problem must be a JSON object with 'params' and 'inputs'");
  const json* params = rd.Get(doc, "", "params", true);
  const json* inputs = rd.Get(doc, "", "inputs", true);
  if (params && !params->is_object()) rd.Error(".params", "params must be an object");
  if (inputs && !inputs->is_object()) rd.Error(".inputs", "inputs must be an object");
  d.ThrowIfErrors();
  DmpcProblemFile pr;
  DmpcParams& p = pr.params;
  if (!ReadScalars(rd, *params, p)) d.ThrowIfErrors();
  rd.Vector(rd.Get(*params, "params", "radii", true), "params.radii", p.N, &p.radii);
  ReadWeights(rd, *params, "Q", p.N, 3, p.Q);
  ReadWeights(rd, *params, "S", p.N, 2, p.S);
  ReadCouplings(rd, *params, p.N, p);
  ReadStates(rd, *inputs, pr);
  if (SaneSizes(p)) ReadWarmStart(rd, *inputs, pr);
  if (p.radii.size() == static_cast<std::size_t>(p.N)) ReadConstraints(rd, *params, p);
  ReadPrevious(rd, *inputs, pr);
  // The library's checks, keys prefixed with "params.".
  const Diagnostics lib = ValidateParams(p, file);
  for (Diagnostic e : lib.All()) {
    e.where.key = "params." + e.where.key;
    d.Error(e.where, e.message);
  }
  d.ThrowIfErrors();
  return pr;
}

DmpcProblemFile ReadDmpcProblem(const std::string& path) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const std::exception& e) {
    throw InputError({path, 0, 0, ""}, e.what());
  }
  return ParseDmpcProblem(text, path);
}

std::string SolveDmpcProblemToJson(const DmpcProblemFile& pr) {
  DmpcProblem pb(pr.params);
  const int n = pb.N(), nu = pb.nu();
  for (std::size_t i = 0; i < pr.previous.size(); ++i) pb.SetPreviousCommand(static_cast<RobotId>(i), pr.previous[i]);
  NashSolver nash(pb);
  Eigen::VectorXd U = pr.U0;
  const std::vector<double> sigma = pb.ProgressFromArcs(pr.s);  // the file gives arcs on the robots' own circles
  const NashResult r = nash.Solve(pr.x, sigma, U);
  const Eigen::VectorXd Ufp = FixedPointSolver(pb).Solve(pr.x, sigma);
  const Eigen::VectorXd Uc = CentralizedSolver(pb).Solve(pr.x, sigma);
  std::string A = "[", B = "[", vo = "[";
  std::vector<double> cost;
  for (RobotId i = 0; i < n; ++i) {
    A += (i ? ", " : "") + Mat2(pb.local(i).model().A);
    B += (i ? ", " : "") + Mat2(pb.local(i).model().B);
    const Twist2 c = CommandFromInput(U.segment<2>(static_cast<Eigen::Index>(i) * nu),
                                      pr.x[static_cast<std::size_t>(i)](2), pb.local(i).step_reference(0));
    vo += std::string(i ? ", " : "") + "[" + Num(c.v) + ", " + Num(c.omega) + "]";
    cost.push_back(pb.LocalCost(i, pr.x, sigma, U));
  }
  std::string out = "{\n";
  out += "  \"A\": " + A + "],\n";
  out += "  \"B\": " + B + "],\n";
  out += "  \"spectral_radius\": " + Num(pb.convergence().spectral_radius) + ",\n";
  out += "  \"u_nash\": " + PerRobot(U, n, nu) + ",\n";
  out += "  \"iterations\": " + std::to_string(r.iterations) + ",\n";
  out += std::string("  \"converged\": ") + (r.status == NashStatus::kConverged ? "true" : "false") + ",\n";
  out += std::string("  \"status\": \"") + ToString(r.status) + "\",\n";
  out += "  \"last_change\": " + Num(r.last_change) + ",\n";
  out += "  \"u_fixed_point\": " + PerRobot(Ufp, n, nu) + ",\n";
  out += "  \"u_centralized\": " + PerRobot(Uc, n, nu) + ",\n";
  out += "  \"v_omega\": " + vo + "],\n";
  out += "  \"cost_local\": " + Vec(cost) + ",\n";
  double total = 0.0;
  for (double c : cost) total += c;
  out += "  \"cost_total_nash\": " + Num(total) + ",\n";
  out += "  \"cost_total_centralized\": " + Num(pb.TotalCost(pr.x, sigma, Uc));
  if (pb.constrained()) {  // issue 11: only with params.constraints, so unconstrained output is unchanged
    out += ",\n  \"qp\": " + QpReport(pb, nash) + ",\n";
    out += "  \"qp_solves\": " + std::to_string(r.qp_solves) + ",\n";
    out += "  \"qp_not_solved\": " + std::to_string(r.qp_not_solved) + ",\n";
    out += "  \"qp_iterations\": " + std::to_string(r.qp_iterations) + ",\n";
    out += "  \"active_robots\": " + std::to_string(r.active_robots);
  }
  out += "\n}\n";
  return out;
}

}  // namespace formsim::control
