"""What stepping formsim from Python costs (issue 13; BENCHMARKS.md "Python bindings").

    PYTHONPATH=build/python /usr/bin/python3 bench/python/python_overhead.py [--repeats 5] \
        [--plugin build/tests/integration/libtest_plugin_follower.so]

1. sim.run() from Python against the C++ loop (runner::Simulation::Run in one C++ call, the same
   compiled code, formsim._formsim._cpp_loop_seconds) on the paper's world: ratio of the medians of
   interleaved repeats (target <= 1.10). Construction is outside both timings.
2. A controller written in Python against the same law in C++ on the kinematic paper world (cheap plant,
   so the controller's share is large) (examples/python/arc_follower.py and the
   plug-in examples/controllers/proportional_follower.cpp): the extra wall time per robot per control
   step [us], and per call (begin + round + decide: 3 calls per robot per step).
Times are CPU seconds of this process (time.process_time), less disturbed by other load than wall time.
The machine is shared: only ratios and differences measured in the same run mean anything; the load
average is printed beside them.
"""
import argparse
import os
import statistics
import sys
import tempfile
import time

import formsim
from formsim import _formsim

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "examples", "python"))
from arc_follower import ArcFollower  # noqa: E402


def timed_run(world, controller=None):
    """CPU seconds of sim.run() (this process; the stepping thread is the only busy one)."""
    sim = formsim.Simulation(world, controller)
    t0 = time.process_time()
    sim.run()
    return time.process_time() - t0, sim


def timed_cpp_loop(world):
    """CPU seconds of Simulation::Run in one C++ call (its construction, measured apart, taken off)."""
    t0 = time.process_time()
    formsim.Simulation(world)
    build = time.process_time() - t0
    t0 = time.process_time()
    _formsim._cpp_loop_seconds(world)
    return time.process_time() - t0 - build


def plugin_world(plugin, folder):
    text = open(formsim.shipped_world("paper_three_robots_kinematic")).read()
    text = text.replace("../models/", os.path.join(SOURCE, "models") + "/")
    text = text.replace("  period: 0.15", f"  type: plugin\n  library: {plugin}\n  period: 0.15")
    path = os.path.join(folder, "plugin.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--plugin", default=os.path.join(SOURCE, "build", "tests", "integration", "libtest_plugin_follower.so"))
    a = ap.parse_args()
    a.plugin = os.path.abspath(a.plugin)
    world = formsim.load_world(formsim.shipped_world("paper_three_robots"))
    print(f"load average before: {os.getloadavg()}")

    cpp, py = [], []
    for _ in range(a.repeats):  # interleaved, so that a change of load hits both
        cpp.append(timed_cpp_loop(world))
        py.append(timed_run(world)[0])
    mc, mp = statistics.median(cpp), statistics.median(py)
    print(f"paper world, {world.duration:g} s, {round(world.duration / world.dt)} ticks, {a.repeats} repeats each")
    print("  CPU time [s] of the stepping loop:")
    print(f"  C++ loop (Simulation::Run)  median {mc:.3f} s  (min {min(cpp):.3f}, max {max(cpp):.3f})")
    print(f"  sim.run() from Python       median {mp:.3f} s  (min {min(py):.3f}, max {max(py):.3f})")
    print(f"  ratio Python / C++          {mp / mc:.3f}  (of the minima: {min(py) / min(cpp):.3f})")

    if os.path.exists(a.plugin):
        with tempfile.TemporaryDirectory() as d:
            pw = formsim.load_world(plugin_world(a.plugin, d))
            kin = formsim.load_world(formsim.shipped_world("paper_three_robots_kinematic"))
            tc, tp = [], []
            steps = None
            for _ in range(a.repeats):
                tc.append(timed_run(pw)[0])
                t, sim = timed_run(kin, ArcFollower)
                tp.append(t)
                steps = sim.control["steps"]
            n = sim.n_robots
            extra = statistics.median(tp) - statistics.median(tc)
            per_robot_step = extra / (steps * n) * 1e6
            print(f"controller, kinematic paper world: {steps} control steps x {n} robots")
            print(f"  C++ plug-in (same law)      median {statistics.median(tc):.3f} s")
            print(f"  Python ArcFollower          median {statistics.median(tp):.3f} s")
            print(f"  extra per robot per control step {per_robot_step:.1f} us "
                  f"(3 calls: {per_robot_step / 3:.1f} us per call)")
    else:
        print(f"(no plug-in at {a.plugin}: controller comparison skipped)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
