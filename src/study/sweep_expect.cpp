// A sweep file's expect: and its judgement over each cell's runs (sweep_expect.hpp).
#include "formsim/study/sweep_expect.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#include "formsim/core/atomic_file.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim/study/sweep_dir.hpp"

namespace formsim::study {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool ParseNumber(const std::string& text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0';
}

const scenario::ExpectationMetric* FindMetric(const std::string& name) {
  for (const auto& m : scenario::ExpectationMetrics())
    if (name == m.name && name != "verdict") return &m;
  return nullptr;
}

// "median", "mean", "min", "max", "q1".."q99".
bool KnownStatistic(const std::string& s) {
  if (s == "median" || s == "mean" || s == "min" || s == "max") return true;
  if (s.size() < 2 || s.size() > 3 || s[0] != 'q') return false;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  const int q = std::stoi(s.substr(1));
  return q >= 1 && q <= 99 && s[1] != '0';
}

std::string MetricNames() {
  std::string names;
  for (const auto& m : scenario::ExpectationMetrics())
    if (std::string(m.name) != "verdict") names += std::string(names.empty() ? "" : ", ") + m.name;
  return names + ", " + kConvergedFraction + ", " + kPassedFraction;
}

// One mapping of metric: {statistic: limit} (and the fractions: metric: number), with an optional where:.
void ReadEntry(const YAML::Node& node, const std::string& key_path, const std::string& file,
               const std::vector<std::string>& axes, std::vector<SweepExpectation>& out, Diagnostics& diags) {
  if (!node.IsMap()) {
    diags.Error(scenario::NodeLocation(node, file, key_path), "expected a mapping of metric: {statistic: limit}");
    return;
  }
  std::vector<Assignment> where;
  if (const YAML::Node w = node["where"]; w.IsDefined()) {
    if (!w.IsMap() || w.size() == 0) {
      diags.Error(scenario::NodeLocation(w, file, key_path + ".where"), "'where' takes a mapping of axis key: value");
    } else {
      for (const auto& kv : w) {
        const std::string k = kv.first.Scalar();
        const SourceLocation at = scenario::NodeLocation(kv.first, file, key_path + ".where." + k);
        if (k == kSeedAxis) diags.Error(at, "a cell holds every seed: 'where' cannot pick one");
        else if (std::find(axes.begin(), axes.end(), k) == axes.end())
          diags.Error(at, "'" + k + "' is not an axis of this sweep");
        where.push_back({k, {ValueText(kv.second), scenario::NodeLocation(kv.second, file, key_path + ".where." + k)}});
      }
    }
  }
  for (const auto& kv : node) {
    const std::string metric = kv.first.Scalar();
    if (metric == "where") continue;
    const std::string path = key_path.empty() ? metric : key_path + "." + metric;
    const SourceLocation at = scenario::NodeLocation(kv.first, file, path);
    if (metric == kConvergedFraction || metric == kPassedFraction) {
      double f = 0.0;
      if (!kv.second.IsScalar() || !ParseNumber(kv.second.Scalar(), &f) || !(f >= 0.0 && f <= 1.0)) {
        diags.Error(scenario::NodeLocation(kv.second, file, path), "'" + metric + "' takes a fraction in [0, 1]: the least share of each cell's runs");
        continue;
      }
      out.push_back({metric, "", f, where, scenario::NodeLocation(kv.second, file, path)});
      continue;
    }
    if (!FindMetric(metric)) {
      diags.Error(at, "unknown metric '" + metric + "' (known: " + MetricNames() + ")");
      continue;
    }
    if (!kv.second.IsMap() || kv.second.size() == 0) {
      diags.Error(scenario::NodeLocation(kv.second, file, path),
                  "'" + metric + "' takes a mapping of statistic: limit (median, mean, min, max, q1..q99), e.g. {median: 0.004, max: 0.008}");
      continue;
    }
    for (const auto& st : kv.second) {
      const std::string stat = st.first.Scalar();
      const SourceLocation sat = scenario::NodeLocation(st.second, file, path + "." + stat);
      double limit = 0.0;
      if (!KnownStatistic(stat)) {
        diags.Error(scenario::NodeLocation(st.first, file, path + "." + stat),
                    "unknown statistic '" + stat + "' (median, mean, min, max, or q1..q99 for a quantile)");
      } else if (!st.second.IsScalar() || !ParseNumber(st.second.Scalar(), &limit) || !std::isfinite(limit) ||
                 (limit < 0.0 && !FindMetric(metric)->lower_bound)) {
        diags.Error(sat, "the limit of " + metric + " " + stat + " must be a finite number" +
                             (FindMetric(metric)->lower_bound ? "" : " >= 0"));
      } else {
        out.push_back({metric, stat, limit, where, sat});
      }
    }
  }
}

// A metric whose limit is a lower bound (min_separation_m, ...) and the two fractions: the statistic must
// reach the limit; the others must stay within it.
bool LowerBound(const SweepExpectation& e) {
  if (e.statistic.empty()) return true;
  const auto* m = FindMetric(e.metric);
  return m && m->lower_bound;
}

std::string Unit(const std::string& metric) {
  if (const auto* m = FindMetric(metric)) return m->unit;
  return "";
}

std::string Where(const SourceLocation& l) {
  return l.file.empty() ? "" : l.file + ":" + std::to_string(l.line) + ":" + std::to_string(l.column) + ": ";
}

std::string Describe(const SweepExpectation& e) {
  char buf[160];
  if (e.statistic.empty()) std::snprintf(buf, sizeof buf, "%s >= %g", e.metric.c_str(), e.limit);
  else std::snprintf(buf, sizeof buf, "%s %s %s %g %s", e.metric.c_str(), e.statistic.c_str(), LowerBound(e) ? ">=" : "<=", e.limit,
                     Unit(e.metric).c_str());
  return buf;
}

// What one run gives: its state, its summary.json and run.json (when complete).
struct RunData {
  bool complete = false;
  Json summary, run;
};

RunData ReadRun(const SweepDir& dir, const RunRecord& r) {
  RunData d;
  const fs::path run_dir = dir.dir / r.out;
  if (CheckRun(dir.dir, r).state != RunState::kComplete) return d;  // the state formsim sweep and report tell
  try {
    d.summary = Json::parse(ReadFile((run_dir / "summary.json").string()));
    d.run = Json::parse(ReadFile((run_dir / "run.json").string()));
    d.complete = d.summary.is_object() && d.run.is_object();
  } catch (const std::exception&) {
    d.complete = false;
  }
  return d;
}

bool Matches(const SweepExpectation& e, const RunRecord& r) {
  for (const Assignment& w : e.where) {
    const auto it = std::find_if(r.axes.begin(), r.axes.end(), [&](const Assignment& a) { return a.key == w.key; });
    if (it == r.axes.end() || it->value.text != w.value.text) return false;
  }
  return true;
}

std::string Label(const RunRecord& r) {
  std::string s;
  for (const Assignment& a : r.axes)
    if (a.key != kSeedAxis) s += std::string(s.empty() ? "" : ", ") + a.key + "=" + a.value.text;
  return s.empty() ? "all runs" : s;
}

// The run's value of `e` (a metric: its worst value, +inf for "never"; a fraction: 1 or 0), or nullopt when
// it has nothing to measure it on.
std::optional<double> RunValue(const SweepExpectation& e, const RunData& d) {
  if (e.metric == kConvergedFraction) {
    const Json* v = d.summary.contains("verdict") ? &d.summary["verdict"] : nullptr;
    if (!v || !v->is_object()) return std::nullopt;
    return v->value("status", "") == "converged" ? 1.0 : 0.0;
  }
  if (e.metric == kPassedFraction) {
    const Json& x = d.run.contains("expectations") ? d.run["expectations"] : Json::array();
    if (!x.is_array()) return std::nullopt;
    for (const Json& r : x)
      if (!r.is_object() || !r.value("passed", false)) return 0.0;
    return 1.0;
  }
  if (!d.summary.contains("metrics") || !d.summary["metrics"].is_object()) return std::nullopt;
  const Json& m = d.summary["metrics"].value(e.metric, Json(nullptr));
  if (!m.is_object() || !m.contains("value")) return std::nullopt;
  const Json& v = m["value"];
  if (v.is_number()) return v.get<double>();
  if (v.is_string() && v.get<std::string>() == "never") return kInf;
  return std::nullopt;
}

}  // namespace

void ReadSweepExpectations(scenario::YamlMap& top, const std::vector<std::string>& axes, std::vector<SweepExpectation>& out,
                           Diagnostics& diags) {
  if (!top.Has("expect")) return;
  const YAML::Node node = top.Child("expect");
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      ReadEntry(node[i], "expect[" + std::to_string(i) + "]", top.file(), axes, out, diags);
  } else {
    ReadEntry(node, "expect", top.file(), axes, out, diags);
  }
}

double Statistic(const std::string& statistic, std::vector<double> v) {
  if (statistic == "mean") {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  }
  std::sort(v.begin(), v.end());
  const double q = statistic == "min" ? 0.0 : statistic == "max" ? 1.0 : statistic == "median" ? 0.5 : std::stoi(statistic.substr(1)) / 100.0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  if (f == 0.0 || v[lo] == v[hi]) return v[lo];
  if (!std::isfinite(v[hi])) return kInf;  // between a finite value and "never"
  return v[lo] + f * (v[hi] - v[lo]);
}

bool StudyJudgement::Passed() const {
  return std::all_of(results.begin(), results.end(), [](const CellResult& r) { return r.passed; });
}

std::vector<std::string> StudyJudgement::Failures() const {
  std::vector<std::string> out;
  for (const CellResult& r : results)
    if (!r.passed) out.push_back(r.message);
  return out;
}

StudyJudgement JudgeStudy(const std::vector<SweepExpectation>& expect, const SweepDir& dir) {
  StudyJudgement j;
  if (expect.empty()) return j;
  std::map<std::string, RunData> data;  // by run id, read once
  std::vector<std::string> cells;       // in manifest order
  std::map<std::string, std::vector<const RunRecord*>> runs_of;
  for (const RunRecord& r : dir.runs) {
    if (!runs_of.count(r.cell)) cells.push_back(r.cell);
    runs_of[r.cell].push_back(&r);
    data[r.id] = ReadRun(dir, r);
  }
  for (const SweepExpectation& e : expect) {
    for (const std::string& cell : cells) {
      const auto& runs = runs_of[cell];
      if (!Matches(e, *runs.front())) continue;
      CellResult res;
      res.cell = cell;
      res.label = Label(*runs.front());
      res.runs = runs.size();
      res.expectation = &e;
      std::vector<double> values;
      std::size_t complete = 0, unmeasured = 0;
      for (const RunRecord* r : runs) {
        const RunData& d = data[r->id];
        if (!d.complete) continue;
        ++complete;
        if (const auto v = RunValue(e, d)) values.push_back(*v);
        else ++unmeasured;
      }
      res.judged = values.size();
      char buf[320];
      const std::string head = Where(e.location) + "expect: " + Describe(e) + ": cell " + res.label + ": ";
      if (complete < runs.size()) {
        std::snprintf(buf, sizeof buf, "%zu of %zu runs are not complete (formsim sweep runs them)", runs.size() - complete, runs.size());
      } else if (unmeasured > 0) {
        std::snprintf(buf, sizeof buf, "%zu of %zu runs have nothing to measure it on", unmeasured, runs.size());
      } else if (e.statistic.empty()) {
        double share = 0.0;
        for (double x : values) share += x;
        share /= static_cast<double>(values.size());
        res.measured = share;
        res.passed = share >= e.limit;
        std::snprintf(buf, sizeof buf, "%.4g of %zu runs", share, runs.size());
      } else {
        const double s = Statistic(e.statistic, values);
        res.measured = s;
        res.passed = LowerBound(e) ? s >= e.limit : s <= e.limit;
        if (std::isfinite(s)) std::snprintf(buf, sizeof buf, "measured %.6g %s over %zu runs", s, Unit(e.metric).c_str(), values.size());
        else std::snprintf(buf, sizeof buf, "measured never (a run that never settles) over %zu runs", values.size());
      }
      res.message = head + buf;
      j.results.push_back(std::move(res));
    }
  }
  return j;
}

std::string ToJson(const StudyJudgement& j) {
  Json out = Json::object();
  out["format_version"] = 1;
  out["passed"] = j.Passed();
  Json list = Json::array();
  for (const CellResult& r : j.results) {
    const SweepExpectation& e = *r.expectation;
    Json where = Json::object();
    for (const Assignment& w : e.where) where[w.key] = w.value.text;
    list.push_back({{"metric", e.metric},
                    {"statistic", e.statistic.empty() ? Json(nullptr) : Json(e.statistic)},
                    {"bound", LowerBound(e) ? "at least" : "at most"},
                    {"limit", e.limit},
                    {"where", where},
                    {"cell", r.cell},
                    {"label", r.label},
                    {"runs", r.runs},
                    {"judged", r.judged},
                    {"measured", r.measured ? (std::isfinite(*r.measured) ? Json(*r.measured) : Json("never")) : Json(nullptr)},
                    {"passed", r.passed},
                    {"message", r.message}});
  }
  out["expectations"] = list;
  return out.dump(2) + "\n";
}

}  // namespace formsim::study
