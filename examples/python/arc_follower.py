"""A formation controller written in Python: a proportional path follower with arc-speed consensus.

Each robot steers onto its circle with a Kanayama-style law on its believed path errors (x_e, y_e,
alpha_e; the paper's eq. 3) and sets its speed along the circle by consensus on the arc gaps to its
neighbours, whose polar angles theta_j it hears in one exchange round:

    v     = R_i (|omega_r| - k_arc sum_j wrap(theta_i - theta_j - s^R_ij / R)) cos(alpha_e) + k_x x_e
    omega = omega_r + v_r (k_y y_e + k_theta sin(alpha_e)),      v_r = |omega_r| R_i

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
    """Proportional path follower with arc-speed consensus (one message round per control step)."""

    def __init__(self, task, params=None):
        super().__init__(task, params)
        unknown = set(self.params) - set(DEFAULTS)
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)} (k_x, k_y, k_theta, k_arc)")
        g = {**DEFAULTS, **self.params}
        self.k_x, self.k_y, self.k_theta, self.k_arc = g["k_x"], g["k_y"], g["k_theta"], g["k_arc"]
        self.polar = formsim.polar_angle(task.initial_belief, task.path)
        self.error = (0.0, 0.0, 0.0)
        self.coupling = 0.0

    def begin(self, inp):
        x_e, y_e, alpha_e, self.polar = formsim.path_error(inp.belief, self.task.path, self.polar)
        self.error = (x_e, y_e, alpha_e)
        return self.polar  # the message's scalar: where this robot is on its circle

    def round(self, r, heard):
        self.coupling = 0.0
        for edge, h in zip(self.task.edges, heard):
            if not h.heard:  # nothing from this neighbour yet: no coupling on this edge
                continue
            desired = edge.separation / self.task.base_radius  # theta_i - theta_j [rad]
            self.coupling += formsim.wrap_angle(self.polar - h.message.scalar - desired)
        return None  # converged, nothing more to send

    def decide(self):
        p = self.task.path
        v_r = abs(p.omega_r) * p.radius
        direction = 1.0 if p.omega_r >= 0.0 else -1.0
        arc_rate = abs(p.omega_r) - self.k_arc * direction * self.coupling  # [rad/s]
        v = p.radius * arc_rate * math.cos(self.error[2]) + self.k_x * self.error[0]
        omega = p.omega_r + v_r * (self.k_y * self.error[1] + self.k_theta * math.sin(self.error[2]))
        return formsim.Command.twist(v, omega)
