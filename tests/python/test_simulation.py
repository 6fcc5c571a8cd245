"""formsim.Simulation: stepping, and the state read between steps - shapes, units, copies."""
import math
import threading

import numpy as np
import pytest

import formsim
from conftest import KINEMATIC, PAPER

# The Bullet robots settle onto the ground in the first ticks: a start pose moves by less than this
# (measured: < 1e-6 m in x, y on the paper's world; margin x100).
START_TOLERANCE_M = 1e-4
# The EKF's initial covariance is diag(0.02^2) (simulation.cpp kInitialCovariance); the first few
# odometry predictions grow it slightly (measured 4.0e-4 .. 4.1e-4 m^2 after 0.1 s).
INITIAL_VARIANCE = 0.02 ** 2


@pytest.fixture
def sim(paper_world):
    return formsim.Simulation(paper_world)


def test_shapes_and_initial_state(sim, paper_world):
    n = 3
    assert sim.n_robots == n and sim.tick == 0 and sim.time == 0.0
    assert sim.total_ticks == round(45.0 * 240)
    for name, shape in [("poses", (n, 3)), ("beliefs", (n, 3)), ("twists", (n, 2)), ("commands", (n, 2)),
                        ("executed_commands", (n, 2)), ("path_errors", (n, 3)), ("covariances", (n, 3, 3))]:
        a = getattr(sim, name)
        assert isinstance(a, np.ndarray) and a.shape == shape and a.dtype == np.float64, name
    assert sim.wheel_speeds.shape == (n, 2)  # the diffbot's two drive wheels
    assert sim.formation_errors.shape == (2,) and sim.separations.shape == (2,)
    assert sim.saturated_ticks.shape == (n,)
    # start poses as the world gives them (angle, distance, heading error about the origin)
    r2 = sim.poses[1]
    assert math.hypot(r2[0], r2[1]) == pytest.approx(0.6, abs=START_TOLERANCE_M)
    assert math.atan2(r2[1], r2[0]) == pytest.approx(0.0, abs=START_TOLERANCE_M)
    assert np.allclose(sim.covariances[0], np.eye(3) * INITIAL_VARIANCE, atol=1e-9)


def test_units_after_stepping(sim):
    sim.step_until(3.0)
    assert sim.time == pytest.approx(sim.tick * sim.dt, abs=1e-12)
    assert 3.0 <= sim.time < 3.0 + sim.dt + 1e-12
    # moving counter-clockwise on circles at omega_r = 1.5 rad/s: v ~ omega_r R (3 m/s outer, 1.5 m/s inner)
    v = sim.twists[:, 0]
    assert v[1] == pytest.approx(1.5, rel=0.2) and v[0] == pytest.approx(3.0, rel=0.2)
    assert np.all(sim.twists[:, 1] == pytest.approx(1.5, rel=0.2))  # yaw rate [rad/s]
    # wheel joint speeds [rad/s] ~ v / wheel radius, far above the body speeds in m/s
    assert np.all(np.abs(sim.wheel_speeds) > 10.0)
    # beliefs are estimates: close to the truth, but not it
    d = np.hypot(*(sim.beliefs[:, :2] - sim.poses[:, :2]).T)
    assert np.all(d < 0.1) and np.all(d > 0.0)
    c = sim.covariances
    assert np.allclose(c, np.transpose(c, (0, 2, 1)))  # symmetric
    assert np.all(np.linalg.eigvalsh(c) > 0.0)          # positive definite
    assert np.all(np.isfinite(sim.formation_errors))
    # control steps at t = 0, 0.15, ..., 2.85: the one at t = 3.0 runs in the next tick, not yet stepped
    assert sim.control["steps"] == round(3.0 / 0.15)
    assert sim.controller_figures["spectral_radius"] > 0.0
    # where step() spent its wall time: every stage, the physics and the controllers took some
    stages = sim.stage_times
    assert set(stages) == {"control", "safety", "actuate", "record", "physics", "health", "proximity", "events", "errors",
                           "sense"}
    assert all(v >= 0.0 for v in stages.values())
    assert stages["physics"] > 0.0 and stages["control"] > 0.0


def test_arrays_are_copies(sim):
    before = sim.poses
    before_copy = before.copy()
    before[:] = 99.0  # writing into a returned array changes nothing in the simulation
    assert not np.any(sim.poses == 99.0)
    sim.step_until(0.5)
    assert np.all(sim.poses != before_copy)  # a new copy each time; the old one is left as it was
    assert np.all(before == 99.0)


def test_run_to_end_and_refusals(paper_world):
    w = formsim.load_world(str(KINEMATIC))
    sim = formsim.Simulation(w)
    assert sim.run() is True
    assert sim.done and sim.tick == sim.total_ticks
    with pytest.raises(RuntimeError, match="the run is over"):
        sim.step()
    assert np.all(np.abs(sim.formation_errors) < 0.01)  # the kinematic paper world converges


def test_world_outlives_python_reference():
    sim = formsim.Simulation(formsim.load_world(str(KINEMATIC)))  # no other reference to the World
    import gc
    gc.collect()
    sim.step_until(1.0)
    assert sim.world.name == "paper_three_robots_kinematic"


def test_link_counters_only_with_radio(sim):
    assert sim.link_counters is None
    w = formsim.load_world(str(PAPER.parent / "paper_consensus_lossy.yaml"))
    s = formsim.Simulation(w)
    s.step_until(3.0)
    c = s.link_counters
    assert c["sent"] > 0 and c["dropped_loss"] > 0  # 20 % loss
    assert c["sent"] == c["delivered"] + c["dropped_loss"] + c["dropped_range"] + c["in_flight"]
    m = s.link_counter_matrix("sent")
    assert m.shape == (3, 3) and m.sum() == c["sent"] and np.all(np.diag(m) == 0)


def test_step_from_another_thread_is_refused_while_busy(paper_world):
    """Stepping releases the GIL; a second thread touching the same Simulation gets RuntimeError, not a
    data race."""
    sim = formsim.Simulation(paper_world)
    errors, done = [], threading.Event()

    def worker():
        sim.step_until(5.0)
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    seen_busy = False
    while not done.is_set():
        try:
            _ = sim.poses
        except RuntimeError as e:
            seen_busy = "another thread" in str(e)
            errors.append(e)
    t.join()
    assert sim.time >= 5.0
    assert seen_busy, "the main thread never saw the stepping thread at work"
