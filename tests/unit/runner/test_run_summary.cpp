// A run's outcome as data (run_summary.hpp): Judge() over the fields of a RunSummary (every expectation
// metric, passing and failing, with its message), the metric table against the world file's, the
// controller figures' aggregation over the team, Summarize() on a small run checked against the run's own
// CSV files, and summary.json / run.json saying what the fields say.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "formsim/control/reference.hpp"
#include "formsim/control/error_state.hpp"
#include "formsim/control/figures.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/run_summary.hpp"
#include "formsim/runner/run_writer.hpp"
#include "formsim/runner/runner.hpp"
#include "formsim/scenario/scenario.hpp"
#include "formsim_test/scratch_dir.hpp"

namespace formsim::runner {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using control::Aggregate;
using control::Figure;
using control::Figures;
const fs::path kWorlds = fs::path(FORMSIM_SOURCE_DIR) / "worlds";
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------------------
// Judge over hand-made fields

// Three robots a, b, c in a chain (edges a-b, b-c), a controller; every figure an expectation reads is set
// so that the worst one is known.
RunSummary HandMade() {
  RunSummary s;
  s.status = "complete";
  s.formation = true;
  EdgeSummary ab, bc;
  ab.i = "a", ab.j = "b", bc.i = "b", bc.j = "c";
  ab.error.rms_window = 0.004, bc.error.rms_window = 0.0123;   // worst: b-c
  ab.error.max_window = 0.020, bc.error.max_window = 0.015;    // worst: a-b
  ab.max_run = 0.30, bc.max_run = 0.45;                        // worst: b-c
  ab.error.settle_time = 12.5, bc.error.settle_time = 7.0;     // worst: a-b
  ab.verdict = Verdict::kNotConverged, bc.verdict = Verdict::kConverged;
  s.edges = {ab, bc};
  s.verdict = VerdictSummary{Verdict::kNotConverged, 1, 2};
  for (const char* name : {"a", "b", "c"}) {
    RobotSummary r;
    r.name = name;
    r.tracking.emplace();
    s.robots.push_back(r);
  }
  (*s.robots[0].tracking)[kYe].rms_window = 0.002, (*s.robots[1].tracking)[kYe].rms_window = 0.006;  // worst: b
  (*s.robots[2].tracking)[kAlphaE].rms_window = 0.03;                                                // worst: c
  s.robots[0].estimation_error_rms = 0.011, s.robots[1].estimation_error_rms = 0.009, s.robots[2].estimation_error_rms = 0.010;
  s.robots[1].saturated_ticks = 40, s.robots[2].saturated_ticks = 40;  // a tie: the first of equal ones is named
  s.controller.emplace();
  s.controller->not_converged_steps = 3;
  // Proximity: b is nearest another robot (0.04 m), c nearest an obstacle (0.07 m); robots a-b touched
  // first (at 2 s), b and the wall later: 3 events.
  s.robots[0].min_separation = 0.05, s.robots[1].min_separation = 0.04, s.robots[2].min_separation = 0.06;
  s.robots[0].min_clearance = 0.09, s.robots[1].min_clearance = 0.08, s.robots[2].min_clearance = 0.07;
  s.proximity.robot_robot = {2, 1, 2.0, 0.1};
  s.proximity.robot_obstacle = {1, 1, 5.0, 0.05};
  PairSummary ab_touch;
  ab_touch.kind = "robot_robot", ab_touch.a = "a", ab_touch.b = "b", ab_touch.events = 2, ab_touch.first_contact = 2.0;
  PairSummary b_wall;
  b_wall.kind = "robot_obstacle", b_wall.a = "b", b_wall.b = "wall", b_wall.events = 1, b_wall.first_contact = 5.0;
  s.proximity.pairs = {ab_touch, b_wall};
  // Two applied events with their recoveries (the second settles later, the first peaks higher).
  for (int k = 0; k < 2; ++k) {
    EventSummary e;
    e.index = static_cast<std::size_t>(k);
    e.label = k == 0 ? "motor_off b" : "wider";
    e.name = k == 0 ? "" : "wider";
    e.applied = true;
    e.t = e.at = k == 0 ? 10.0 : 20.0;
    e.recovery.emplace();
    e.recovery->peak = k == 0 ? 0.25 : 0.125;
    e.recovery->settle_time = k == 0 ? 4.0 : 6.5;
    s.events.push_back(e);
  }
  return s;
}

scenario::Expectation Expect(const std::string& metric, double limit) {
  scenario::Expectation e;
  e.metric = metric;
  e.limit = limit;
  e.location = {"w.yaml", 12, 3, "expect." + metric};
  return e;
}

struct MetricCase {
  const char* metric;
  double worst;
  const char* whose;
  const char* unit;
  bool lower = false;  // a lower bound: a limit above the worst fails
};
void PrintTo(const MetricCase& c, std::ostream* os) { *os << c.metric; }
// The worst value of each numeric metric on HandMade() and whose it is.
const MetricCase kMetricCases[] = {
    {"formation_rms_max", 0.0123, "edge b-c", "m"},   {"formation_max", 0.020, "edge a-b", "m"},
    {"formation_run_max", 0.45, "edge b-c", "m"},     {"settle_time_max", 12.5, "edge a-b", "s"},
    {"y_e_rms_max", 0.006, "robot b", "m"},           {"alpha_e_rms_max", 0.03, "robot c", "rad"},
    {"estimation_error_rms_max", 0.011, "robot a", "m"}, {"saturated_ticks_max", 40.0, "robot b", "ticks"},
    {"not_converged_steps_max", 3.0, "controller", "steps"},
    {"collisions_max", 3.0, "robots a-b (first)", "events"},
    {"min_separation_m", 0.04, "robot b", "m", true}, {"min_clearance_m", 0.07, "robot c", "m", true},
    {"recovery_time_max", 6.5, "event wider at 20 s", "s"},  {"recovery_peak_max", 0.25, "event motor_off b at 10 s", "m"},
};

class JudgeMetric : public ::testing::TestWithParam<MetricCase> {};

// Each metric measures the worst field; a limit at that value passes (limits are inclusive), one below fails
// (above, for a lower bound) with the line the CLI prints: the expectation's place, the metric, limit, whose
// and the measured value.
TEST_P(JudgeMetric, MeasuresTheWorstFieldAndFailsBelowIt) {
  const MetricCase& c = GetParam();
  const RunSummary s = HandMade();
  const double below = c.lower ? c.worst * 2 : c.worst / 2;  // a limit the worst value fails
  const std::vector<scenario::Expectation> expect = {Expect(c.metric, c.worst), Expect(c.metric, below)};
  const RunJudgement j = Judge(s, expect);
  ASSERT_EQ(j.expectations.size(), 2u);
  const ExpectationResult& at = j.expectations[0];
  const ExpectationResult& under = j.expectations[1];
  EXPECT_EQ(at.metric, c.metric);
  ASSERT_TRUE(at.measured.has_value());
  EXPECT_EQ(*at.measured, c.worst);
  EXPECT_EQ(at.worst, c.whose);
  EXPECT_EQ(at.limit, c.worst);
  EXPECT_TRUE(at.passed);
  EXPECT_FALSE(under.passed);
  char line[256];
  std::snprintf(line, sizeof line, "w.yaml:12:3: expect: %s %s %g %s: %s measured %.6g %s", c.metric, c.lower ? ">=" : "<=", below,
                c.unit, c.whose, c.worst, c.unit);
  EXPECT_EQ(under.message, line);
  EXPECT_EQ(j.Failures(), std::vector<std::string>{line});
  EXPECT_FALSE(j.Passed());
  EXPECT_EQ(j.verdict, "not_converged");
}

INSTANTIATE_TEST_SUITE_P(EveryMetric, JudgeMetric, ::testing::ValuesIn(kMetricCases),
                         [](const auto& info) { return std::string(info.param.metric); });

TEST(Judge, TheMetricCasesCoverEveryNumericMetric) {
  std::vector<std::string> covered, numeric;
  for (const MetricCase& c : kMetricCases) covered.push_back(c.metric);
  for (const auto& m : scenario::ExpectationMetrics())
    if (std::string(m.name) != "verdict") numeric.push_back(m.name);
  EXPECT_EQ(covered, numeric);
}

// The world file's metric names (scenario::ExpectationMetrics, what `expect:` accepts) and the table that
// measures them are the same list: a metric the parser accepts always has a measure.
TEST(Judge, EveryMetricTheWorldFileAcceptsHasAMeasure) {
  std::vector<std::string> parsed, measured;
  for (const auto& m : scenario::ExpectationMetrics())
    if (std::string(m.name) != "verdict") parsed.push_back(m.name);
  for (const ExpectationMeasure& m : ExpectationMeasures()) measured.push_back(m.metric);
  EXPECT_EQ(parsed, measured);
  EXPECT_EQ(FindExpectationMeasure("verdict"), nullptr);
  EXPECT_EQ(FindExpectationMeasure("no_such_metric"), nullptr);
}

TEST(Judge, AnEdgeThatNeverSettlesMeasuresInfinityAndSaysSo) {
  RunSummary s = HandMade();
  s.edges[1].error.settle_time.reset();
  const std::vector<scenario::Expectation> expect = {Expect("settle_time_max", 25.0)};
  const RunJudgement j = Judge(s, expect);
  EXPECT_EQ(j.expectations[0].measured, kInf);
  EXPECT_EQ(j.expectations[0].worst, "edge b-c");
  EXPECT_FALSE(j.expectations[0].passed);
  EXPECT_EQ(j.expectations[0].message, "w.yaml:12:3: expect: settle_time_max <= 25 s: edge b-c never settles");
  const Json run = Json::parse(ToRunJson(s, j));
  EXPECT_EQ(run["expectations"][0]["measured"], "never");
}

// Without a formation (no edges, no tracking) or a controller there is nothing to measure: the expectation
// fails, says so, and run.json records measured null and no worst.
TEST(Judge, NothingToMeasureFails) {
  RunSummary s;
  s.status = "complete";
  RobotSummary r;
  r.name = "solo";
  s.robots = {r};
  const std::vector<scenario::Expectation> expect = {Expect("formation_rms_max", 0.01), Expect("y_e_rms_max", 0.01),
                                                     Expect("estimation_error_rms_max", 0.01), Expect("not_converged_steps_max", 0)};
  const RunJudgement j = Judge(s, expect);
  for (const ExpectationResult& e : j.expectations) {
    EXPECT_FALSE(e.measured.has_value()) << e.metric;
    EXPECT_FALSE(e.passed) << e.metric;
    EXPECT_NE(e.message.find("this run has nothing to measure it on"), std::string::npos) << e.message;
  }
  EXPECT_EQ(j.expectations[0].message, "w.yaml:12:3: expect: formation_rms_max <= 0.01 m: this run has nothing to measure it on");
  EXPECT_EQ(j.verdict, "");
  const Json run = Json::parse(ToRunJson(s, j));
  EXPECT_TRUE(run["expectations"][0]["measured"].is_null());
  EXPECT_FALSE(run["expectations"][0].contains("worst"));
  EXPECT_TRUE(run["verdict"].is_null());
}

struct VerdictCase {
  std::optional<Verdict> run;  // nullopt: no formation edges
  const char* required;
  bool passed;
};

TEST(Judge, VerdictConvergedOrNotConvergedAsRequired) {
  const VerdictCase cases[] = {
      {Verdict::kConverged, "converged", true},        {Verdict::kNotConverged, "converged", false},
      {Verdict::kDiverging, "converged", false},       {Verdict::kConverged, "not_converged", true},
      {Verdict::kNotConverged, "not_converged", true}, {Verdict::kDiverging, "not_converged", false},
      {std::nullopt, "converged", false},              {std::nullopt, "not_converged", false},
  };
  for (const VerdictCase& c : cases) {
    RunSummary s;
    if (c.run) s.verdict = VerdictSummary{*c.run, 0, 1};
    scenario::Expectation e;
    e.metric = "verdict";
    e.verdict = c.required;
    e.location = {"", 0, 0, "--expect verdict=" + std::string(c.required)};
    const std::vector<scenario::Expectation> expect = {e};
    const RunJudgement j = Judge(s, expect);
    const std::string got = c.run ? ToString(*c.run) : "none";
    SCOPED_TRACE(got + " against " + c.required);
    EXPECT_EQ(j.expectations[0].passed, c.passed);
    EXPECT_EQ(j.expectations[0].measured_verdict, got);
    EXPECT_EQ(j.expectations[0].message,
              "--expect verdict=" + std::string(c.required) + ": expect: verdict " + c.required + ": the run's verdict is " + got);
    EXPECT_EQ(j.verdict, c.run ? got : "");
    const Json run = Json::parse(ToRunJson(s, j));
    EXPECT_EQ(run["expectations"][0], (Json{{"metric", "verdict"}, {"required", c.required}, {"measured", got}, {"passed", c.passed}}));
  }
}

// ---------------------------------------------------------------------------------------------------------
// Controller figures over the team

TEST(Figures, EachAggregateOverTheTeam) {
  const std::vector<Figures> reports = {
      {{"events", 1.0}, {"mean", 1.0, Aggregate::kMean}, {"max", 4.0, Aggregate::kMax}, {"min", 4.0, Aggregate::kMin}},
      {{"events", 2.0}, {"mean", 2.0, Aggregate::kMean}, {"max", 7.0, Aggregate::kMax}, {"min", -2.0, Aggregate::kMin}},
      {{"events", 4.0}, {"mean", 6.0, Aggregate::kMean}, {"max", 5.0, Aggregate::kMax}, {"min", 3.0, Aggregate::kMin}},
  };
  const Figures team = control::AggregateOverTeam(reports);
  const Figures want = {{"events", 7.0}, {"mean", 3.0, Aggregate::kMean}, {"max", 7.0, Aggregate::kMax}, {"min", -2.0, Aggregate::kMin}};
  EXPECT_EQ(team, want);
}

// A figure only some robots report is made over those; names come in the order first reported; the
// lowest-numbered reporter's Aggregate decides; no robots, no figures.
TEST(Figures, OverTheRobotsThatReportIt) {
  const std::vector<Figures> reports = {
      {{"a", 3.0, Aggregate::kMean}},
      {{"b", 10.0, Aggregate::kMax}, {"a", 5.0, Aggregate::kSum}},
      {},
      {{"b", 20.0, Aggregate::kMin}},
  };
  const Figures want = {{"a", 4.0, Aggregate::kMean}, {"b", 20.0, Aggregate::kMax}};
  EXPECT_EQ(control::AggregateOverTeam(reports), want);
  EXPECT_TRUE(control::AggregateOverTeam({}).empty());
}

TEST(Figures, AggregateNamesRoundTrip) {
  for (Aggregate a : {Aggregate::kSum, Aggregate::kMean, Aggregate::kMax, Aggregate::kMin})
    EXPECT_EQ(control::ParseAggregate(control::AggregateName(a)), a);
  EXPECT_FALSE(control::ParseAggregate("average").has_value());
  EXPECT_EQ(Figure("n", 3).value, 3.0);  // integers are taken as they are (a count, a size)
  EXPECT_EQ(Figure("n", 3).aggregate, Aggregate::kSum);  // the default: plug-ins of ABI 1 summed every figure
}

// A controller that drives its reference circle and reports one figure of each kind, valued robot id + 1.
class ReportingController final : public control::RobotController {
 public:
  explicit ReportingController(const control::RobotTask& task) : task_(task) {}
  bool Begin(const control::ControlInput&, control::Message&) override { return false; }
  control::RoundOutput Round(int, std::span<const control::Heard>, control::Message&) override { return {}; }
  control::Command Decide() override {
    control::Command c;
    control::StepReference r;  // its reference: |omega_r| R_i and omega_r on the paper's circles
    control::ReferenceSchedule(task_.path, task_.reference, 0.0, 0.0, task_.period, std::span<control::StepReference>(&r, 1));
    c.twist = {r.v, r.omega};
    return c;
  }
  control::Figures Report() const override {
    const double v = task_.id + 1.0;
    return {{"summed", v}, {"mean", v, Aggregate::kMean}, {"max", v, Aggregate::kMax}, {"min", v, Aggregate::kMin}};
  }

 private:
  control::RobotTask task_;
};

PreparedWorld Short(const std::string& world, double duration) {
  return Prepare((kWorlds / world).string(),
                 {scenario::ParseOverride("duration=" + std::to_string(duration), {"--set duration", 0, 0, ""})});
}

// Robots 1, 2, 3 report 1, 2, 3: the team's figures in summary.json are 6 (sum), 2 (mean), 3 (max), 1 (min).
TEST(Figures, SummaryJsonHasTheTeamsFigures) {
  const PreparedWorld w = Short("paper_three_robots_kinematic.yaml", 1.0);
  test_support::ScratchDir tmp;
  Simulation sim(w, [](const control::RobotTask& t) { return std::make_unique<ReportingController>(t); }, "reporting");
  RunWriter writer(sim, (tmp.path() / "run").string());
  sim.AddObserver(&writer);
  sim.Run();
  const RunSummary s = Summarize(sim, "complete", {}, {});
  writer.Write(s, Judge(s, {}));
  const Json own = Json::parse(ReadFile((tmp.path() / "run" / "summary.json").string()))["controller"]["reporting"];
  EXPECT_EQ(own, (Json{{"summed", 6.0}, {"mean", 2.0}, {"max", 3.0}, {"min", 1.0}}));
  const Figures want = {{"summed", 6.0}, {"mean", 2.0, Aggregate::kMean}, {"max", 3.0, Aggregate::kMax}, {"min", 1.0, Aggregate::kMin}};
  ASSERT_TRUE(s.controller.has_value());
  EXPECT_EQ(s.controller->figures, want);
}

// ---------------------------------------------------------------------------------------------------------
// Summarize on a small run, and the files written from it

// The columns of one CSV file (header names -> cells as doubles; an empty cell is NaN).
std::map<std::string, std::vector<double>> ReadColumns(const fs::path& path) {
  std::istringstream in(ReadFile(path.string()));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream h(line); std::getline(h, line, ',');) names.push_back(line);
  std::map<std::string, std::vector<double>> cols;
  for (std::string row; std::getline(in, row);) {
    std::istringstream r(row);
    std::string cell;
    for (const std::string& n : names) {
      std::getline(r, cell, ',');
      cols[n].push_back(cell.empty() ? std::nan("") : std::stod(cell));
    }
  }
  return cols;
}

// The largest |value| of column `value` over the rows whose column `key` is `k`; the last such |value|.
std::pair<double, double> MaxAndLast(const std::map<std::string, std::vector<double>>& cols, const std::string& key, double k,
                                     const std::string& value) {
  double max = 0.0, last = std::nan("");
  for (std::size_t r = 0; r < cols.at(key).size(); ++r)
    if (cols.at(key)[r] == k) max = std::max(max, std::abs(cols.at(value)[r])), last = std::abs(cols.at(value)[r]);
  return {max, last};
}

// The lossy consensus world in Bullet with EKFs cut to 3 s: every section of both files is present (edges,
// verdict, tracking, estimation, pose fixes, health, controller figures, meter, links).
class SmallRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new PreparedWorld(Short("paper_consensus_lossy.yaml", 3.0));
    world_->scenario.expect = {Expect("formation_rms_max", 1.0), Expect("y_e_rms_max", 1e-6)};
    dir_ = new test_support::ScratchDir("small_run");
    result_ = new RunResult(runner::Run(*world_, {(dir_->path() / "run").string()}));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
    delete world_;
  }
  static fs::path File(const char* name) { return dir_->path() / "run" / name; }
  static PreparedWorld* world_;
  static test_support::ScratchDir* dir_;
  static RunResult* result_;
};
PreparedWorld* SmallRun::world_ = nullptr;
test_support::ScratchDir* SmallRun::dir_ = nullptr;
RunResult* SmallRun::result_ = nullptr;

// 3 s at 1/240 s; the run's final |error| and largest |error| of every edge are the last and largest of its
// rows in formation.csv (the same doubles, printed with 17 digits), and every robot's largest |y_e| over the
// last 10 s (the whole 3 s run) the largest of its rows in trace.csv.
TEST_F(SmallRun, SummarizeAgreesWithTheRunsOwnTables) {
  const RunSummary& s = result_->summary;
  EXPECT_EQ(s.status, "complete");
  EXPECT_EQ(s.steps, 720);
  EXPECT_EQ(s.sim_time, 720 * world_->scenario.physics.dt);
  EXPECT_TRUE(s.error.empty());
  const auto formation = ReadColumns(File("formation.csv"));
  ASSERT_EQ(s.edges.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto [max, last] = MaxAndLast(formation, "edge", static_cast<double>(k), "error");
    EXPECT_EQ(s.edges[k].max_run, max) << k;
    EXPECT_EQ(s.edges[k].error.final_value, last) << k;
    EXPECT_EQ(s.edges[k].error.max_window, max) << k;  // the window (10 s) covers the whole run
  }
  EXPECT_EQ(s.edges[0].i, "r1");
  EXPECT_EQ(s.edges[1].j, "r3");
  ASSERT_TRUE(s.verdict.has_value());
  EXPECT_EQ(s.verdict->edges, 2u);
  EXPECT_EQ(s.verdict->status, std::max(s.edges[0].verdict, s.edges[1].verdict));
  const auto trace = ReadColumns(File("trace.csv"));
  ASSERT_EQ(s.robots.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(s.robots[i].tracking.has_value());
    EXPECT_EQ((*s.robots[i].tracking)[kYe].max_window, MaxAndLast(trace, "robot", static_cast<double>(i), "y_e").first) << i;
    ASSERT_TRUE(s.robots[i].pose_fixes.has_value());
    EXPECT_GT(s.robots[i].pose_fixes->applied, 0);
    EXPECT_TRUE(s.robots[i].health.has_value());  // Bullet: the physics health check's figures
    EXPECT_EQ(s.robots[i].wheels.size(), 2u);
  }
  // The controller: consensus, one round per step, its messages counted once by the meter and once per link.
  ASSERT_TRUE(s.controller.has_value());
  const ControllerSummary& c = *s.controller;
  EXPECT_EQ(c.type, "consensus");
  EXPECT_EQ(c.steps, 20);  // control ticks 0, 36, ..., 684 (T = 0.15 s)
  EXPECT_EQ(c.iterations_max, 1);
  ASSERT_TRUE(c.meter.has_value() && c.links.has_value());
  long long sent = 0, dropped = 0;
  for (const LinkSummary& l : *c.links) sent += l.sent, dropped += l.dropped;
  EXPECT_EQ(sent, c.meter->messages_sent);
  EXPECT_EQ(sent, 4 * c.steps);  // chain of three: four directed links, one message each per step
  EXPECT_GT(dropped, 0);         // 20 % loss over 80 messages
  EXPECT_EQ(c.figures.size(), 4u);
}

TEST_F(SmallRun, TheJudgementIsTheWorldsExpectations) {
  const RunJudgement& j = result_->judgement;
  ASSERT_EQ(j.expectations.size(), 2u);
  EXPECT_TRUE(j.expectations[0].passed);
  EXPECT_FALSE(j.expectations[1].passed);  // 1 um of cross-track error: not after 3 s
  ASSERT_EQ(j.Failures().size(), 1u);
  EXPECT_NE(j.Failures()[0].find("expect: y_e_rms_max <= 1e-06 m: robot "), std::string::npos) << j.Failures()[0];
  EXPECT_EQ(j.verdict, ToString(result_->summary.verdict->status));
}

// runner::Run returns what it wrote: the files are the struct printed, byte for byte.
TEST_F(SmallRun, TheFilesArePrintedFromTheResult) {
  EXPECT_EQ(ReadFile(File("summary.json").string()), ToSummaryJson(result_->summary));
  EXPECT_EQ(ReadFile(File("run.json").string()), ToRunJson(result_->summary, result_->judgement));
}

void ExpectStats(const Json& j, const SeriesStats& s, bool with_settle) {
  EXPECT_EQ(j["final"].get<double>(), s.final_value);
  EXPECT_EQ(j["rms_last_10s"].get<double>(), s.rms_window);
  EXPECT_EQ(j["max_last_10s"].get<double>(), s.max_window);
  if (!with_settle) return;
  EXPECT_EQ(j["settle_time_s"].is_null() ? std::nullopt : std::optional(j["settle_time_s"].get<double>()), s.settle_time);
}

// summary.json says what the fields say, key by key.
TEST_F(SmallRun, SummaryJsonSaysWhatTheFieldsSay) {
  const RunSummary& s = result_->summary;
  const Json j = Json::parse(ToSummaryJson(s));
  EXPECT_EQ(j["status"], s.status);
  EXPECT_EQ(j["world"], "paper_consensus_lossy");
  EXPECT_EQ(j["plant"], "bullet");
  EXPECT_EQ(j["sim_time_s"].get<double>(), s.sim_time);
  EXPECT_EQ(j["real_time_factor"].get<double>(), s.real_time_factor);
  ASSERT_EQ(j["edges"].size(), s.edges.size());
  for (std::size_t k = 0; k < s.edges.size(); ++k) {
    const Json& e = j["edges"][k];
    EXPECT_EQ(e["i"], s.edges[k].i);
    EXPECT_EQ(e["j"], s.edges[k].j);
    EXPECT_EQ(e["desired_m"].get<double>(), s.edges[k].desired);
    ExpectStats(e["formation_error_m"], s.edges[k].error, true);
    EXPECT_EQ(e["formation_error_m"]["max_run"].get<double>(), s.edges[k].max_run);
    EXPECT_EQ(e["verdict"]["status"], ToString(s.edges[k].verdict));
    EXPECT_EQ(e["verdict"]["mean_abs_last_10s"].get<double>(), s.edges[k].trend.mean_abs_last);
    EXPECT_TRUE(e["verdict"]["mean_abs_previous_10s"].is_null());  // a 3 s run has no window before the last
  }
  EXPECT_EQ(j["verdict"]["status"], ToString(s.verdict->status));
  EXPECT_EQ(j["verdict"]["edges_converged"].get<std::size_t>(), s.verdict->edges_converged);
  ASSERT_EQ(j["robots"].size(), s.robots.size());
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const Json& r = j["robots"][i];
    const RobotSummary& f = s.robots[i];
    EXPECT_EQ(r["name"], f.name);
    ExpectStats(r["x_e_m"], (*f.tracking)[kXe], false);
    ExpectStats(r["y_e_m"], (*f.tracking)[kYe], false);
    ExpectStats(r["alpha_e_rad"], (*f.tracking)[kAlphaE], false);
    EXPECT_EQ(r["estimation_error_rms_m"].get<double>(), *f.estimation_error_rms);
    const Json& p = r["pose_fixes"];
    EXPECT_EQ(p["measured"].get<long long>(), f.pose_fixes->measured);
    EXPECT_EQ(p["delivered"].get<long long>(), f.pose_fixes->delivered);
    EXPECT_EQ(p["skipped_outage"].get<long long>(), f.pose_fixes->skipped_outage);
    EXPECT_EQ(p["applied"].get<long long>(), f.pose_fixes->applied);
    EXPECT_EQ(p["applied_delayed"].get<long long>(), f.pose_fixes->applied_delayed);
    EXPECT_EQ(p["rejected"].get<long long>(), f.pose_fixes->rejected);
    EXPECT_EQ(r["saturated_ticks"].get<long long>(), f.saturated_ticks);
    EXPECT_EQ(r["slip_rms"].get<double>(), f.slip_rms);
    EXPECT_EQ(r["slip_max_abs"].get<double>(), f.slip_max_abs);
    EXPECT_EQ(r["tipped"].get<bool>(), f.tipped);
    EXPECT_EQ(r.contains("stalled_steps"), f.stalled_steps > 0);
  }
  const ControllerSummary& c = *s.controller;
  const Json& cj = j["controller"];
  EXPECT_EQ(cj["type"], c.type);
  EXPECT_EQ(cj["centralized"].get<bool>(), c.centralized);
  EXPECT_EQ(cj["steps"].get<long long>(), c.steps);
  EXPECT_EQ(cj["iterations_mean"].get<double>(), c.iterations_mean);
  EXPECT_EQ(cj["iterations_max"].get<long long>(), c.iterations_max);
  EXPECT_EQ(cj["not_converged_steps"].get<long long>(), c.not_converged_steps);
  EXPECT_EQ(cj["messages_sent"].get<long long>(), c.meter->messages_sent);
  EXPECT_EQ(cj["time_per_step_us"].get<double>(), c.meter->time_per_step_us);
  ASSERT_EQ(cj["consensus"].size(), c.figures.size());
  for (const Figure& f : c.figures) EXPECT_EQ(cj["consensus"][f.name].get<double>(), f.value) << f.name;
  EXPECT_EQ(j["estimator"], "ekf");
  ASSERT_EQ(j["links"].size(), c.links->size());
  for (std::size_t k = 0; k < c.links->size(); ++k) {
    const Json& l = j["links"][k];
    const LinkSummary& f = (*c.links)[k];
    EXPECT_EQ(l["from"], f.from);
    EXPECT_EQ(l["to"], f.to);
    EXPECT_EQ(l["sent"].get<long long>(), f.sent);
    EXPECT_EQ(l["delivered"].get<long long>(), f.delivered);
    EXPECT_EQ(l["dropped"].get<long long>(), f.dropped);
    EXPECT_EQ(l["dropped_range"].get<long long>(), f.dropped_range);
    EXPECT_EQ(l["late"].get<long long>(), f.late);
  }
  EXPECT_EQ(j["rounds_per_period"].get<int>(), c.rounds_per_period);
}

// run.json says what the fields say, key by key; while running it said the header with "running".
TEST_F(SmallRun, RunJsonSaysWhatTheFieldsSay) {
  const RunSummary& s = result_->summary;
  const RunJudgement& jd = result_->judgement;
  const Json j = Json::parse(ToRunJson(s, jd));
  const RunHeader& h = s.header;
  EXPECT_EQ(j["format_version"], kRunFormatVersion);
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["world_file"], h.world_file);
  EXPECT_EQ(j["world_hash_fnv1a64"], h.world_hash);
  EXPECT_EQ(j["base_world"], h.base_world);  // --set duration: the world was overridden
  ASSERT_EQ(j["overrides"].size(), 1u);
  EXPECT_EQ(j["overrides"][0]["key"], "duration");
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), h.seed);
  EXPECT_EQ(j["dt_s"].get<double>(), h.dt);
  EXPECT_EQ(j["controller"], (Json{{"type", "consensus"}, {"centralized", false}}));
  EXPECT_FALSE(j.contains("error"));
  EXPECT_EQ(j["steps"].get<long long>(), s.steps);
  EXPECT_EQ(j["wall_time_s"].get<double>(), s.timing.wall_time);
  EXPECT_EQ(j["setup_time_s"].get<double>(), s.timing.setup_time);
  EXPECT_EQ(j["real_time_factor_end_to_end"].get<double>(), s.real_time_factor_end_to_end);
  EXPECT_EQ(j["threads"].get<int>(), s.timing.threads);
  EXPECT_EQ(j["peak_rss_bytes"].get<double>(), s.peak_rss_bytes);
  ASSERT_EQ(j["stage_wall_time_s"].size(), s.stage_wall_times.size());
  for (const auto& [name, seconds] : s.stage_wall_times) EXPECT_EQ(j["stage_wall_time_s"][name].get<double>(), seconds) << name;
  EXPECT_EQ(j["trace_rate_hz"].get<double>(), s.trace_rate_hz);
  EXPECT_EQ(j["files"], (Json{{"trace", "trace.csv"}, {"formation", "formation.csv"}, {"summary", "summary.json"}}));
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const Json& r = j["robots"][i];
    const RobotSummary& f = s.robots[i];
    EXPECT_EQ(r["urdf"], f.urdf);
    ASSERT_EQ(r["wheels"].size(), f.wheels.size());
    EXPECT_EQ(r["wheels"][0]["joint"], f.wheels[0].joint);
    EXPECT_EQ(r["wheels"][0]["side"], f.wheels[0].side);
    EXPECT_EQ(r["wheel_radius_m"].get<double>(), f.wheel_radius);
    EXPECT_EQ(r["track_m"].get<double>(), f.track);
    EXPECT_EQ(r["max_torque_nm"].get<double>(), f.max_torque);
    EXPECT_EQ(r["max_speed_radps"].get<double>(), f.max_speed);
    EXPECT_EQ(r["max_tilt_rad"].get<double>(), f.max_tilt);
    EXPECT_TRUE(r["tipped_at_s"].is_null());
    EXPECT_EQ(r["stalled_steps"].get<long long>(), f.stalled_steps);
    EXPECT_EQ(r["health"]["speed_limit_mps"].get<double>(), f.health->speed_limit);
    EXPECT_EQ(r["health"]["peak_fraction"]["yaw_rate"].get<double>(), f.health->yaw_rate_peak);
  }
  EXPECT_EQ(j["warnings"].get<std::vector<std::string>>(), s.warnings);
  EXPECT_EQ(j["verdict"], jd.verdict);
  ASSERT_EQ(j["expectations"].size(), 2u);
  const Json& e = j["expectations"][1];
  EXPECT_EQ(e["metric"], "y_e_rms_max");
  EXPECT_EQ(e["limit"].get<double>(), 1e-6);
  EXPECT_EQ(e["measured"].get<double>(), *jd.expectations[1].measured);
  EXPECT_EQ(e["worst"], jd.expectations[1].worst);
  EXPECT_EQ(e["passed"], false);
  const Json running = Json::parse(ToRunJson(h));
  EXPECT_EQ(running["status"], "running");
  for (const char* key : {"format_version", "world_file", "world_hash_fnv1a64", "base_world", "overrides", "seed", "plant", "dt_s", "controller"})
    EXPECT_EQ(running[key], j[key]) << key;
  EXPECT_EQ(running.size(), 11u);  // nothing but the header
}

}  // namespace
}  // namespace formsim::runner
