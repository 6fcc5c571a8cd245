// Algorithm 1 of the paper run as message exchanges over the simulated network (src/comms), one
// LocalProblem per robot, each robot working from its own estimate and what it has heard.
//
// Timing model (docs/comms.md has the whole story):
//   * At a control tick k0 (step c) every robot computes its error state from its estimate and sends
//     (s_i(k), its warm-start plan) - S1/S2 of Algorithm 1 - to its neighbours.
//   * Round p (1-based) runs at tick k0 + (p - 1) * hop, hop = the largest link latency in ticks: each robot
//     takes its mailbox, solves eq. 16 against the newest plan heard from each neighbour (a lost or late
//     message leaves the last plan heard in place), and sends its new plan.
//   * The iteration stops when max_i ||u_i^{p+1} - u_i^p|| <= eps (S4's test over all robots, as in the
//     paper; evaluated by the simulator) or after the rounds that fit before `command_deadline`
//     (comms::MakeRoundSchedule). Each robot's command (the first input of its plan) then takes effect on
//     that tick; until then the previous command stays in force.
//   * With ideal links (latency 0, no loss) all rounds run inside tick k0 and the result equals the
//     in-process NashSolver exactly (tested).
//   * A neighbour never heard from exerts no formation pull (its s_j is taken where the edge is satisfied).
#pragma once
#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "formsim/comms/mailbox.hpp"
#include "formsim/comms/network.hpp"
#include "formsim/control/error_state.hpp"
#include "formsim/control/nash.hpp"

namespace formsim::runner {

class DistributedNash {
 public:
  // `problem` must outlive this object. `initial` are the robots' beliefs at t = 0 (unwrapping start).
  DistributedNash(const control::DmpcProblem& problem, std::vector<control::CirclePath> paths, const comms::LinkDef& link,
                  std::uint64_t seed, double dt, Tick period_ticks, Tick deadline_ticks, std::span<const Pose2> initial);

  // Advances on tick `tick`: on control ticks starts a step from `belief`; runs the rounds due this tick.
  // `truth` gives the radio distances. When a step finishes, writes the new commands and returns true.
  bool Tick_(Tick tick, std::span<const Pose2> belief, std::span<const Pose2> truth, std::span<Twist2> commands);

  const control::NashResult& last_result() const { return last_; }
  const comms::Network& network() const { return net_; }
  const comms::RoundSchedule& schedule() const { return schedule_; }

 private:
  void Send(Tick tick, int round, bool last, std::span<const Pose2> truth);
  void Round(Tick tick, std::span<const Pose2> truth);

  const control::DmpcProblem& problem_;
  std::vector<control::CirclePath> paths_;
  comms::Network net_;
  std::vector<comms::Mailbox> mail_;
  comms::RoundSchedule schedule_;
  Tick period_ticks_;
  std::vector<control::ErrorState> err_;
  std::vector<Eigen::Vector3d> x_;
  std::vector<double> s_;
  std::vector<Eigen::VectorXd> plan_, next_;
  std::vector<std::vector<control::NeighbourPlan>> nbr_;
  std::vector<std::vector<double>> neutral_u_;
  std::int64_t step_ = -1;
  int round_ = 0;        // next round to run (0 = no step in progress)
  Tick step_start_ = 0;
  control::NashResult last_;
};

}  // namespace formsim::runner
