// The non-MPC baselines on fixed inputs: the Micaelli-Samson path-following law (on the circle it gives the
// reference twist; off it, it turns back; its Lyapunov function does not grow), the consensus speed law
// (behind -> faster, ahead -> slower, clamped; stale and unheard neighbours counted, stale arcs
// dead-reckoned) and leader-follower (star graph offsets, the leader ignores everybody, followers count
// steps without a fresh leader message).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "formsim/control/consensus_robot.hpp"
#include "formsim/control/leader_follower_robot.hpp"
#include "formsim/control/model.hpp"
#include "formsim/control/path_following.hpp"

namespace formsim::control {
namespace {

// Pure arithmetic on the same inputs: equal to rounding [m/s, rad/s, m].
constexpr double kExact = 1e-12;
constexpr double kSeparation = 0.5;  // s^R of the test edges [m]

// The circle of `radius` [m] about the origin, concentric with the 1 m base circle travelled at omega_r (its
// sign the direction).
path::ParallelPath Circle(double radius, double omega_r = 1.5) {
  return path::ParallelPath::Concentric(std::make_shared<const path::Path>(path::Path::Circle({0, 0}, 1.0, omega_r < 0)), radius);
}
// The paper's reference on the 1 m base circle: |omega_r| R and omega_r.
path::ReferenceMotion Reference(double omega_r) {
  path::ReferenceMotion r;
  r.speed = std::abs(omega_r) * 1.0;
  r.yaw_rate = omega_r;
  return r;
}

// On the circle at polar angle phi, heading along the direction of travel, `lateral_out` [m] outside.
Pose2 OnCircle(const path::ParallelPath& c, double phi, double lateral_out = 0.0, double heading_offset = 0.0) {
  const double dir = c.base().clockwise() ? -1.0 : 1.0, d = c.circle_radius() + lateral_out;
  return {d * std::cos(phi), d * std::sin(phi), WrapAngle(phi + dir * 0.5 * std::numbers::pi + heading_offset)};
}

RobotTask Task(RobotId id, double radius, std::vector<EdgeTask> edges, double omega_r = 1.5) {
  RobotTask t;
  t.id = id;
  t.team_size = 3;
  t.path = Circle(radius, omega_r);
  t.reference = Reference(omega_r);
  t.edges = std::move(edges);
  for (EdgeTask& e : t.edges) e.path_j = Circle(e.path_j.circle_radius(), omega_r);
  t.period = 0.15;
  t.initial_belief = OnCircle(t.path, 0.0);
  return t;
}

// A message holding xi and the time of its belief.
Message Arc(double xi, double t) {
  Message m;
  PackArc(xi, t, m);
  return m;
}

// Heard from j: the message sent in control step `step` (round 0).
Heard FreshFrom(RobotId j, const Message& m, std::int64_t step = 0) { return {j, true, true, step, 0, &m}; }
// The newest message held from j is still the one of `step`: nothing new arrived since.
Heard StaleFrom(RobotId j, const Message& m, std::int64_t step) { return {j, true, false, step, 0, &m}; }

// One control step of `c` at time t with belief `pose` and what it hears.
Command Step(RobotController& c, double t, const Pose2& pose, std::vector<Heard> heard) {
  ControlInput in;
  in.t = t;
  in.belief = pose;
  Message out;
  c.Begin(in, out);
  c.Round(1, heard, out);
  return c.Decide();
}

TEST(PathFollowing, OnTheCircleGivesTheReferenceTwistBothWays) {
  for (double omega_r : {1.5, -1.5}) {
    const path::ParallelPath c = Circle(2.0, omega_r);
    const PathCoordinates pc = ToPathCoordinates(OnCircle(c, 0.7), c, 0.7);
    EXPECT_NEAR(pc.lateral, 0.0, kExact);
    EXPECT_NEAR(pc.heading_error, 0.0, kExact);
    const double v_r = ReferenceSpeed(c.circle_radius(), omega_r);
    EXPECT_NEAR(PathFollowingYawRate(pc, v_r, GainsFromBandwidth(1.5, 1.0, v_r), 0.1), omega_r, kExact);
  }
}

TEST(PathFollowing, LateralOffsetIsPositiveLeftOfTravelAndTheLawTurnsBack) {
  const path::ParallelPath ccw = Circle(2.0, 1.5), cw = Circle(2.0, -1.5);
  // 0.2 m outside: right of travel for ccw (d < 0), left of travel for cw (d > 0).
  EXPECT_NEAR(ToPathCoordinates(OnCircle(ccw, 0.0, 0.2), ccw, 0.0).lateral, -0.2, kExact);
  EXPECT_NEAR(ToPathCoordinates(OnCircle(cw, 0.0, 0.2), cw, 0.0).lateral, 0.2, kExact);
  const PathFollowingGains g = GainsFromBandwidth(1.5, 1.0, 3.0);
  // Outside a ccw circle the robot turns left harder than the circle's rate at its radius; outside a cw circle,
  // right harder.
  const double out_ccw = PathFollowingYawRate(ToPathCoordinates(OnCircle(ccw, 0.0, 0.2), ccw, 0.0), 3.0, g, 0.1);
  EXPECT_GT(out_ccw, 3.0 / 2.2);
  const double out_cw = PathFollowingYawRate(ToPathCoordinates(OnCircle(cw, 0.0, 0.2), cw, 0.0), 3.0, g, 0.1);
  EXPECT_LT(out_cw, -3.0 / 2.2);
  // Heading to the left of the tangent on the circle (ccw): turn right relative to the circle's rate.
  const double left = PathFollowingYawRate(ToPathCoordinates(OnCircle(ccw, 0.0, 0.0, 0.3), ccw, 0.0), 3.0, g, 0.1);
  EXPECT_LT(left, 1.5);
}

TEST(PathFollowing, LyapunovFunctionNeverGrowsOnTheUnicycle) {
  // V = k_d d^2 / 2 + theta~^2 / 2 along eq. 1 integrated finely (1 ms Euler steps) under the law from a start
  // 0.4 m outside and 0.35 rad off: V decreases by four orders of magnitude in 10 s, never growing by more than the Euler error.
  const path::ParallelPath c = Circle(2.0);
  const double v = 3.0;
  const PathFollowingGains g = GainsFromBandwidth(1.5, 1.0, v);
  constexpr double kDt = 1e-3;            // [s]
  constexpr double kEulerSlack = 1e-6;    // V may rise by this per step from the integration error alone
  constexpr double kFinalVMax = 1e-5;     // after 10 s; measured 1.40e-6 (from V(0) = 0.081)
  Pose2 p = OnCircle(c, 0.0, 0.4, 0.35);
  double phi = 0.0, v_prev = INFINITY;
  for (int k = 0; k < 10000; ++k) {
    const PathCoordinates pc = ToPathCoordinates(p, c, phi);
    phi = pc.hint;
    const double V = 0.5 * g.k_lateral * pc.lateral * pc.lateral + 0.5 * pc.heading_error * pc.heading_error;
    ASSERT_LE(V, v_prev + kEulerSlack) << "at step " << k;
    v_prev = V;
    const double w = PathFollowingYawRate(pc, v, g, 0.1);
    p.x += v * std::cos(p.yaw) * kDt;
    p.y += v * std::sin(p.yaw) * kDt;
    p.yaw = WrapAngle(p.yaw + w * kDt);
  }
  EXPECT_LT(v_prev, kFinalVMax);
}

TEST(SpeedCorrection, BehindIsFasterAndItClamps) {
  bool sat = true;
  EXPECT_NEAR(SpeedCorrection(-0.1, 1.0, 0.3, &sat), 0.1, kExact);  // behind (progress in the direction of travel): faster
  EXPECT_FALSE(sat);
  EXPECT_NEAR(SpeedCorrection(0.1, 1.0, 0.3, &sat), -0.1, kExact);  // ahead: slower
  EXPECT_NEAR(SpeedCorrection(2.0, 1.0, 0.3, &sat), -0.3, kExact);
  EXPECT_TRUE(sat);
}

// Robot 1 of a chain 0 - 1 - 2 on the 1 m base circle; its neighbours on 2 m circles.
std::vector<EdgeTask> MiddleEdges() { return {{0, -kSeparation, 1.0, Circle(2.0)}, {2, kSeparation, 1.0, Circle(2.0)}}; }

TEST(Consensus, OnPathWithSatisfiedSeparationsDrivesTheReference) {
  ConsensusRobotController c(ConsensusParams{}, Task(1, 1.0, MiddleEdges()));
  const Message m0 = Arc(kSeparation, 0.0), m2 = Arc(-kSeparation, 0.0);  // xi_0 - xi_1 = s^R_01, xi_1 - xi_2 = s^R_12
  const Command cmd = Step(c, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, m0), FreshFrom(2, m2)});
  EXPECT_NEAR(cmd.twist.v, 1.5, kExact);  // v_r = |omega_r| R_i
  EXPECT_NEAR(cmd.twist.omega, 1.5, kExact);
  EXPECT_NEAR(c.arc_error(), 0.0, kExact);
}

TEST(Consensus, BehindSpeedsUpAheadSlowsDownByTheGain) {
  ConsensusParams p;
  p.k_c = 1.0;
  constexpr double kLag = 0.1;  // robot 1 this far behind both neighbours' wishes [m]
  ConsensusRobotController behind(p, Task(1, 1.0, MiddleEdges()));
  const Message m0 = Arc(kSeparation + kLag, 0.0), m2 = Arc(-kSeparation + kLag, 0.0);
  const Command fast = Step(behind, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, m0), FreshFrom(2, m2)});
  EXPECT_NEAR(behind.arc_error(), -2 * kLag, kExact);
  EXPECT_NEAR(fast.twist.v, 1.5 * (1.0 + p.k_c * 2 * kLag), kExact);
  ConsensusRobotController ahead(p, Task(1, 1.0, MiddleEdges()));
  const Message a0 = Arc(kSeparation - kLag, 0.0), a2 = Arc(-kSeparation - kLag, 0.0);
  const Command slow = Step(ahead, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, a0), FreshFrom(2, a2)});
  EXPECT_NEAR(slow.twist.v, 1.5 * (1.0 - p.k_c * 2 * kLag), kExact);
  EXPECT_GT(slow.twist.omega, 0.0);
}

TEST(Consensus, ClockwiseBehindAlsoSpeedsUp) {
  ConsensusParams p;
  RobotTask t = Task(1, 1.0, MiddleEdges(), -1.5);
  t.initial_belief = OnCircle(t.path, 0.0);
  ConsensusRobotController c(p, t);
  // Travelling clockwise, progress xi grows clockwise; neighbours further along (higher xi) than wanted: robot 1
  // is behind.
  const Message m0 = Arc(kSeparation + 0.1, 0.0), m2 = Arc(-kSeparation + 0.1, 0.0);
  const Command cmd = Step(c, 0.0, t.initial_belief, {FreshFrom(0, m0), FreshFrom(2, m2)});
  EXPECT_GT(cmd.twist.v, 1.5);
  EXPECT_LT(cmd.twist.omega, 0.0);
}

TEST(Consensus, SpeedCorrectionSaturatesAndIsCounted) {
  ConsensusParams p;
  p.max_correction = 0.2;
  ConsensusRobotController c(p, Task(1, 1.0, MiddleEdges()));
  const Message m0 = Arc(kSeparation + 3.0, 0.0), m2 = Arc(-kSeparation + 3.0, 0.0);
  const Command cmd = Step(c, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, m0), FreshFrom(2, m2)});
  EXPECT_NEAR(cmd.twist.v, 1.5 * 1.2, kExact);
  EXPECT_EQ(c.Report().back(), (Figure{"speed_correction_saturated_steps", 1.0}));
}

TEST(Consensus, StaleNeighbourIsDeadReckonedAndCounted) {
  // Step 0 hears both neighbours; in step 1 nothing new came from neighbour 0, whose arc moved omega_r R T on
  // the reference motion since its message of step 0.
  constexpr double kT = 0.15;
  const Message m0 = Arc(kSeparation, 0.0), m2 = Arc(-kSeparation, 0.0), m2b = Arc(-kSeparation + 1.5 * kT, kT);
  const Pose2 later = OnCircle(Circle(1.0), 1.5 * kT);  // robot 1 on the reference motion too
  ConsensusRobotController c(ConsensusParams{}, Task(1, 1.0, MiddleEdges()));
  Step(c, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, m0, 0), FreshFrom(2, m2, 0)});
  const Command cmd = Step(c, kT, later, {StaleFrom(0, m0, 0), FreshFrom(2, m2b, 1)});
  EXPECT_NEAR(cmd.twist.v, 1.5, kExact);  // extrapolated to where it is: no correction
  const Figures f = c.Report();
  EXPECT_EQ(f[0], (Figure{"steps_with_stale_neighbour", 1.0}));
  EXPECT_EQ(f[1], (Figure{"stale_neighbour_messages", 1.0}));
  EXPECT_EQ(f[2], (Figure{"steps_with_unheard_neighbour", 0.0}));
  ConsensusParams hold;
  hold.extrapolate = false;
  ConsensusRobotController h(hold, Task(1, 1.0, MiddleEdges()));
  Step(h, 0.0, OnCircle(Circle(1.0), 0.0), {FreshFrom(0, m0, 0), FreshFrom(2, m2, 0)});
  const Command held = Step(h, kT, later, {StaleFrom(0, m0, 0), FreshFrom(2, m2b, 1)});
  EXPECT_NEAR(h.arc_error(), 1.5 * kT, kExact);  // the held value makes the robot look ahead
  EXPECT_LT(held.twist.v, 1.5);
}

TEST(Consensus, NeverHeardNeighbourExertsNoPullAndIsCounted) {
  ConsensusRobotController c(ConsensusParams{}, Task(1, 1.0, MiddleEdges()));
  const Message m2 = Arc(-kSeparation + 0.2, 0.0);  // robot 1 is 0.2 m behind robot 2's wish
  const Heard none{0, false, false, -1, 0, nullptr};
  const Command cmd = Step(c, 0.0, OnCircle(Circle(1.0), 0.0), {none, FreshFrom(2, m2)});
  EXPECT_NEAR(c.arc_error(), -0.2, kExact);
  EXPECT_GT(cmd.twist.v, 1.5);
  EXPECT_EQ(c.Report()[2], (Figure{"steps_with_unheard_neighbour", 1.0}));
}

// Chain 0 - 1 - 2 with s^R_01 = s^R_12 = kSeparation, as RobotTasks builds it (both directions).
std::vector<RobotTask> Chain() {
  return {Task(0, 2.0, {{1, kSeparation, 100.0, Circle(1.0)}}), Task(1, 1.0, MiddleEdges()),
          Task(2, 2.0, {{1, -kSeparation, 100.0, Circle(1.0)}})};
}

TEST(LeaderStar, OffsetsAreSummedAlongTheFormationGraph) {
  std::vector<RobotTask> star;
  ASSERT_EQ(LeaderStarTasks(Chain(), 0, star), "");
  ASSERT_EQ(star[0].edges.size(), 2u);
  EXPECT_EQ(star[0].edges[0].j, 1);
  EXPECT_NEAR(star[0].edges[1].separation, 2 * kSeparation, kExact);  // s^R_02 = s^R_01 + s^R_12
  ASSERT_EQ(star[2].edges.size(), 1u);
  EXPECT_EQ(star[2].edges[0].j, 0);
  EXPECT_NEAR(star[2].edges[0].separation, -2 * kSeparation, kExact);
  EXPECT_NEAR(star[2].edges[0].path_j.circle_radius(), 2.0, kExact);
  // The middle robot as leader: both others one edge away.
  ASSERT_EQ(LeaderStarTasks(Chain(), 1, star), "");
  EXPECT_NEAR(star[0].edges[0].separation, kSeparation, kExact);
  EXPECT_NEAR(star[2].edges[0].separation, -kSeparation, kExact);
}

TEST(LeaderStar, DisconnectedOrInconsistentGraphsAreRefused) {
  std::vector<RobotTask> tasks = Chain(), star;
  tasks[1].edges.pop_back();
  tasks[2].edges.clear();
  EXPECT_NE(LeaderStarTasks(tasks, 0, star, std::vector<std::string>{"a", "b", "c"}).find("robot c is not connected"),
            std::string::npos);
  tasks = Chain();
  tasks[0].edges.push_back({2, 0.1, 1.0, Circle(2.0)});  // a ring whose separations do not add up (0.1 != 2 s^R)
  tasks[2].edges.push_back({0, -0.1, 1.0, Circle(2.0)});
  EXPECT_NE(LeaderStarTasks(tasks, 0, star).find("do not add up"), std::string::npos);
}

TEST(LeaderFollower, LeaderDrivesTheReferenceWhateverItHears) {
  std::vector<RobotTask> star;
  ASSERT_EQ(LeaderStarTasks(Chain(), 0, star), "");
  LeaderFollowerRobotController leader(LeaderFollowerParams{}, star[0]);
  ControlInput in;
  in.belief = OnCircle(Circle(2.0), 0.0);
  Message out;
  EXPECT_TRUE(leader.Begin(in, out));
  EXPECT_NEAR(out.scalar, 0.0, kExact);
  const Heard none{1, false, false, -1, 0, nullptr};
  const std::vector<Heard> heard{none, none};
  leader.Round(1, heard, out);
  EXPECT_NEAR(leader.Decide().twist.v, 3.0, kExact);
  EXPECT_NEAR(leader.Decide().twist.omega, 1.5, kExact);
}

TEST(LeaderFollower, FollowerKeepsItsOffsetAndCountsLostLeaderMessages) {
  std::vector<RobotTask> star;
  ASSERT_EQ(LeaderStarTasks(Chain(), 0, star), "");
  LeaderFollowerParams p;
  LeaderFollowerRobotController f(p, star[2]);
  ControlInput in;
  in.belief = OnCircle(Circle(2.0), 0.0);
  Message out;
  EXPECT_FALSE(f.Begin(in, out)) << "followers send nothing";
  // Leader at xi_L = 2 s^R: satisfied. Then 0.1 m further ahead: the follower is behind and speeds up.
  const Message ok = Arc(2 * kSeparation, 0.0), ahead = Arc(2 * kSeparation + 0.1, 0.0);
  EXPECT_NEAR(Step(f, 0.0, in.belief, {FreshFrom(0, ok, 0)}).twist.v, 3.0, kExact);
  EXPECT_NEAR(Step(f, 0.0, in.belief, {FreshFrom(0, ahead, 1)}).twist.v, 3.0 * (1.0 + p.k_f * 0.1), kExact);
  // Lost: step 1's message is still the newest. Dead-reckoned a period on, at a belief a period on along the
  // circle: the 0.1 m of step 1 remain, nothing more.
  const Pose2 later = OnCircle(Circle(2.0), 1.5 * 0.15);
  EXPECT_NEAR(Step(f, 0.15, later, {StaleFrom(0, ahead, 1)}).twist.v, 3.0 * (1.0 + p.k_f * 0.1), 1e-9);
  const Heard none{0, false, false, -1, 0, nullptr};
  EXPECT_NEAR(Step(f, 0.3, later, {none}).twist.v, 3.0, kExact);  // never heard: reference speed
  const Figures r = f.Report();
  EXPECT_EQ(r[0], (Figure{"steps_without_fresh_leader_message", 2.0}));
  EXPECT_EQ(r[1], (Figure{"steps_leader_never_heard", 1.0}));
}

}  // namespace
}  // namespace formsim::control
