"""A formation controller written in Python: a proportional path follower with progress consensus.

Each robot steers onto its own path with a Kanayama-style law on its believed path errors (x_e, y_e,
alpha_e; the paper's eq. 3) and sets its speed along the path by consensus on the progress gaps to its
neighbours, whose progress sigma_j on the base path it hears in one exchange round:

    e     = sum_j (sigma_i - sigma_j - s^R_ij)                      [m of base path]
    v     = (v_r - k_arc e / g) cos(alpha_e) + k_x x_e
    omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e))

(v_r, omega_r) is the reference of the robot's virtual vehicle over the control period and g its progress
gain (formsim.reference_at, formsim.progress_gains; on the paper's circles |omega_r| R_i, omega_r and
R / R_i). It works on every path kind the same way.

It is the law of the C++ plug-in examples/controllers/proportional_follower.cpp, operation for operation,
so that both give the same trace bytes (tests/python/test_controller.py checks it). Parameters
(controller.params or the constructor's params): k_x [1/s] 1.0, k_y [1/m^2] 2.0, k_theta [1/m] 2.0,
k_arc [1/s] 1.0.

Use it from a world file as `controller: {type: python, class: arc_follower:ArcFollower}` (this folder on
sys.path, or the world file beside this one), or pass the class: formsim.Simulation(world, ArcFollower).
"""
import math

import formsim

DEFAULTS = {"k_x": 1.0, "k_y": 2.0, "k_theta": 2.0, "k_arc": 1.0}


class ArcFollower(formsim.Controller):
    """Proportional path follower with progress consensus (one message round per control step)."""

    def __init__(self, task, params=None):
        super().__init__(task, params)
        unknown = set(self.params) - set(DEFAULTS)
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)} (k_x, k_y, k_theta, k_arc)")
        g = {**DEFAULTS, **self.params}
        self.k_x, self.k_y, self.k_theta, self.k_arc = g["k_x"], g["k_y"], g["k_theta"], g["k_arc"]
        self.hint = math.nan  # the projection's hint: none yet, search the whole path
        self.sigma = 0.0
        self.error = (0.0, 0.0, 0.0)
        self.coupling = 0.0
        self.ref = (0.0, 0.0)
        self.gain = 1.0

    def begin(self, inp):
        x_e, y_e, alpha_e, self.sigma, self.hint = formsim.path_error(inp.belief, self.task.path, self.hint)
        self.error = (x_e, y_e, alpha_e)
        t = self.task
        self.ref = formsim.reference_at(t.path, t.reference, self.sigma, inp.t, t.period)
        self.gain = formsim.progress_gains(t.path, t.reference, self.sigma, inp.t, t.period)[0]
        return self.sigma  # the message's scalar: this robot's progress on the base path

    def round(self, r, heard):
        self.coupling = 0.0
        for edge, h in zip(self.task.edges, heard):
            if not h.heard:  # nothing from this neighbour yet: no coupling on this edge
                continue
            self.coupling += self.sigma - h.message.scalar - edge.separation
        return None  # converged, nothing more to send

    def on_task_change(self, task, change):
        """A formation change (world events): new separations or neighbours, read from self.task next round."""
        self.task = task
        return True

    def decide(self):
        v_r, omega_r = self.ref
        v = (v_r - self.k_arc * self.coupling / self.gain) * math.cos(self.error[2]) + self.k_x * self.error[0]
        omega = omega_r + v_r * (self.k_y * self.error[1] + self.k_theta * math.sin(self.error[2]))
        return formsim.Command.twist(v, omega)
