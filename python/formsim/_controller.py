"""formsim.Controller: the base class of a formation controller written in Python.

It is the per-robot interface of formsim's C++ controllers (control::RobotController,
docs/controllers.md), with Python values: one instance per robot; each control step the simulation calls
begin(), then round(1, heard), ... up to max_rounds(), then decide().
"""


class Controller:
    """A per-robot formation controller. Subclass it and override begin(), round() and decide().

    Each control step (every task.period seconds):
      begin(inp)        inp: ControlInput (t, step, belief: Pose2, covariance: 3x3) - the robot's
                        estimate, never the ground truth. Return the message its neighbours hear first:
                        a Message, a number (its scalar), a sequence of up to 16 numbers (its values),
                        or None to send nothing.
      round(r, heard)   r = 1, 2, ...: heard is a list with one Heard per task edge (task.edges order):
                        the newest message from that neighbour (heard, fresh, step, round, message).
                        Return RoundOutput(converged, change, message) or None (converged, send nothing).
                        The step ends after the round in which every robot converged, or after
                        max_rounds() rounds.
      decide()          the command: Command.twist(v, omega), Command.wheel_speeds(left, right) or a
                        (v [m/s], omega [rad/s]) pair. It is saturated at the drive's limits and held
                        until the next step ends.
      report()          optional: a dict of figures for summary.json's controller section, asked for
                        at the end of the run. A value is a number (summed over the robots) or a
                        (number, "sum" | "mean" | "max" | "min") pair: how the team's figure is made
                        from the robots' (a count of one robot's control steps: "max").

      on_task_change(task, change)
                        optional: a formation change of the world's events gave the robot a new task
                        (new separations, neighbours added or removed); change is a TaskChange
                        (t, edges, neighbours). Called between control steps, before the next begin().
                        Return True when the controller has taken the new task over (e.g. set
                        self.task = task); False (the default) and the simulation makes a new
                        controller for the robot with cls(task, params) (a list of instances: the same
                        instance with its task attribute set again). Faults - a dead motor, a silent
                        radio, lost pose fixes - are never announced: a controller sees them only in
                        what it senses and hears (docs/events.md).

    The simulation constructs it as cls(task, params): task is this robot's RobotTask (id, path, edges,
    period, drive limits, initial belief), params the world's controller.params (a dict of numbers).
    Be deterministic: the same inputs must give the same outputs (runs are byte-reproducible).
    An exception raised here stops the simulation and reaches the caller of step()/run().
    """

    def __init__(self, task=None, params=None):
        self.task = task
        self.params = dict(params or {})

    def max_rounds(self):
        """Exchange rounds per control step this controller wants at most (>= 1). Read once."""
        return 1

    def begin(self, inp):
        """Start of a control step: returns the round-0 message (or None)."""
        return None

    def round(self, r, heard):
        """Round r (1-based) with what was heard from each neighbour: returns a RoundOutput or None."""
        return None

    def decide(self):
        """The command once the step has ended."""
        raise NotImplementedError(f"{type(self).__name__}.decide() must return the robot's command")

    def on_task_change(self, task, change):
        """A formation change gave this robot a new task: True = taken over, False = make a new controller."""
        return False

    def report(self):
        """Figures for summary.json at the end of the run: a dict of numbers (summed over the robots) or
        of (number, "sum" | "mean" | "max" | "min") pairs."""
        return {}
