// The message exchange of one control step among a team's RobotControllers (robot_controller.hpp), in
// process or over the simulated radio (src/comms). This is where Algorithm 1's rounds are scheduled; what
// a round computes is the controller's.
//
// In process (the paper's ideal exchange): at a control tick every robot's Begin message is heard at once;
// round r gives each robot its neighbours' messages of round r - 1; all rounds run inside the control tick.
// Over the radio: messages travel the links of comms::Network (latency, loss, range, seeded), robots keep the
// newest message heard from each neighbour (comms::Mailbox), and round p runs at offset (p - 1) * hop ticks
// (comms::MakeRoundSchedule); the rounds that do not fit before `command_deadline` are not run. With ideal
// links both give the same bytes (tested). In both, the step ends after the round in which every robot
// reports converged, or after the last scheduled round; its commands take effect then.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "formsim/comms/mailbox.hpp"
#include "formsim/comms/network.hpp"
#include "formsim/control/robot_controller.hpp"
#include "formsim/runner/controller_guard.hpp"

namespace formsim::runner {

class Parallel;

struct RadioSettings {
  comms::LinkDef link;
  std::uint64_t seed = 0;
  double dt = 0.0;          // physics step [s]
  Tick deadline_ticks = 0;  // latest offset after the control tick at which the command may take effect
};

class Exchange {
 public:
  // `team` (one controller per task, in robot id order) must outlive the exchange. `period_ticks`: the
  // control period in physics ticks. `radio`: none = in process. `parallel` (optional, must outlive the
  // exchange): the robots' Begin, Round and Decide calls run on its threads (the radio's delivery and the
  // mailboxes stay on the calling thread); what a round reports is reduced in id order afterwards.
  Exchange(std::span<const std::unique_ptr<control::RobotController>> team, const std::vector<control::RobotTask>& tasks,
           Tick period_ticks, std::optional<RadioSettings> radio, const Parallel* parallel = nullptr);

  // Runs what falls on tick `tick`: on a control tick, Begin from `inputs` (N); then the rounds due now.
  // `positions` are the true poses (radio distances). When the step ends, writes `commands` (N) and returns true.
  // Every controller call is checked (controller_guard.hpp): after a fault Advance does nothing more and
  // returns false, and fault() says what went wrong (the lowest-numbered robot's).
  bool Advance(Tick tick, std::span<const control::ControlInput> inputs, std::span<const Pose2> positions,
               std::span<control::Command> commands);

  // World events. A formation change: the robots' new tasks (N, in id order), in force from the next control
  // step (call it between steps): neighbour lists, what each robot hears, the round schedule.
  bool SetTasks(const std::vector<control::RobotTask>& tasks);  // false: a new controller failed MaxRounds (fault())
  // Robot i's controller has stopped (robot_stop): it is no longer called and sends nothing; its neighbours
  // keep the last message they heard from it (in process too, never fresh again).
  void SetSilent(std::size_t i);
  // The radio (no-ops in process): the links between a and b, both directions (b = -1: every link of a) go
  // down or up; every link's loss and latency change (the round schedule follows at the next step).
  void SetLinks(RobotId a, RobotId b, bool up);
  void ChangeLinks(std::optional<double> loss, std::optional<double> latency);

  const control::StepInfo& last() const { return last_; }
  // A controller call that broke the contract (also MaxRounds() < 1, found at construction), or none.
  const std::optional<ControllerFault>& fault() const { return fault_; }
  const comms::Network* network() const { return net_ ? &*net_ : nullptr; }
  const comms::RoundSchedule& schedule() const { return schedule_; }
  std::span<const RobotId> neighbours(RobotId i) const { return nbr_ids_[static_cast<std::size_t>(i)]; }

 private:
  void Send(Tick tick, int round, bool last, std::span<const Pose2> positions);
  void Round(Tick tick, std::span<const Pose2> positions);
  void GatherIdeal(std::size_t i);
  void GatherRadio(std::size_t i);
  // f(i) for every robot, on parallel_'s threads if any and if the last call of the same kind (`work_s`:
  // its wall time [s], 0 before the first) took at least kMinParallelWorkS (parallel.hpp): a controller's
  // cost is not known in advance (a plug-in's round may cost 1000 times the Nash DMPC's), so each kind times
  // itself; the first call runs inline. Where f runs does not change the results.
  void ForEachRobot(const std::function<void(std::size_t)>& f, double& work_s) const;
  bool Faulted();  // moves the first robot's fault (if any) to fault_
  int GuardedMaxRounds(std::size_t i);  // robot i's MaxRounds(), checked (>= 1) like every controller call
  void MakeSchedule();

  std::span<const std::unique_ptr<control::RobotController>> team_;
  const Parallel* parallel_;
  double begin_s_ = 0.0, round_s_ = 0.0, decide_s_ = 0.0;  // ForEachRobot's last wall time of each kind [s]
  std::vector<std::vector<RobotId>> nbr_ids_;  // per robot, in its task's edge order
  std::optional<comms::Network> net_;
  std::vector<comms::Mailbox> mail_;           // radio only
  comms::RoundSchedule schedule_;
  Tick period_ticks_;
  Tick deadline_ticks_ = 0;                    // radio: RadioSettings::deadline_ticks
  int max_rounds_ = 1;
  bool schedule_dirty_ = false;                // the radio's latency changed: new schedule at the next step
  std::vector<char> silent_;                   // per robot: its controller stopped (robot_stop)
  std::vector<control::Message> sent_, next_;  // per robot: the message of the last round, and this round's
  std::vector<bool> sends_;                    // per robot: it sends this round
  std::vector<control::RoundOutput> outs_;     // per robot: its Round's output (written in parallel)
  std::vector<char> begun_;                    // per robot: Begin's result (written in parallel)
  std::vector<std::int64_t> sent_round_;       // in process: the round each robot's sent_ belongs to
  std::vector<std::int64_t> sent_step_;        // in process: and its step
  std::vector<std::vector<control::Heard>> heard_;
  std::vector<std::vector<control::Message>> heard_msgs_;  // radio: copies of the newest payload per neighbour
  std::int64_t step_ = -1;
  int round_ = 0;  // next round to run (0 = no step in progress)
  Tick step_start_ = 0;
  control::StepInfo last_;
  double now_ = 0.0;  // time of the tick being advanced [s]
  std::vector<std::optional<ControllerFault>> faults_;  // per robot (written in parallel)
  std::optional<ControllerFault> fault_;
};

}  // namespace formsim::runner
