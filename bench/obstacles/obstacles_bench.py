#!/usr/bin/env python3
"""Issue 21's benchmark: a world with 30 robots and 100 obstacles against the same world without them, per
robot-step, measured side by side in one run (the two worlds alternate, REPEATS times each; the medians
are compared). The robots drive scripted lanes through a field of pillars, boxes and walls placed beside
their lanes (the broadphase pairs them; no robot's lane is blocked, so both worlds simulate the same
motion and the difference is the cost of the obstacles: Bullet's static bodies and the proximity stage).

    /usr/bin/python3 bench/obstacles/obstacles_bench.py [--formsim build/src/apps/formsim] [--repeats 5]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile

ROBOTS = 30
OBSTACLES = 100
LANE_SPACING_M = 1.5   # between the robots' lanes (y)
DURATION_S = 10.0


def world(with_obstacles, urdf):
    lines = ["name: obstacles_bench_%s" % ("with" if with_obstacles else "without"), "seed: 1",
             "duration: %g" % DURATION_S, "physics: {dt: 0.004166666666666667}", "output: {trace_rate: 10}"]
    if with_obstacles:
        lines.append("obstacles:")
        # 100 obstacles between the lanes: every lane gap gets some, spread along x over the robots' run.
        for k in range(OBSTACLES):
            gap = k % (ROBOTS - 1)
            y = (gap + 0.5) * LANE_SPACING_M
            x = 1.0 + 9.0 * (k // (ROBOTS - 1)) / math.ceil(OBSTACLES / (ROBOTS - 1)) + 0.7 * (gap % 3)
            kind = k % 3
            if kind == 0:
                lines.append("  - {name: o%d, kind: cylinder, radius: 0.2, position: [%.3f, %.3f]}" % (k, x, y))
            elif kind == 1:
                lines.append("  - {name: o%d, kind: box, size: [0.4, 0.3, 0.4], pose: {x: %.3f, y: %.3f, yaw: 0.4}}" % (k, x, y))
            else:
                lines.append("  - {name: o%d, kind: wall, from: [%.3f, %.3f], to: [%.3f, %.3f], thickness: 0.1}"
                             % (k, x - 0.4, y, x + 0.4, y))
    lines.append("robots:")
    for i in range(ROBOTS):
        lines.append("  - {name: r%d, urdf: %s, start: {x: 0, y: %.3f, yaw: 0}, command: {type: twist, segments: "
                     "[{until: %g, v: 0.8, omega: 0}]}}" % (i, urdf, i * LANE_SPACING_M, DURATION_S))
    return "\n".join(lines) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.normpath(os.path.join(here, "..", ".."))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--formsim", default=os.path.join(root, "build", "src", "apps", "formsim"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    urdf = os.path.join(root, "models", "formsim_diffbot.urdf")
    per = {"without": [], "with": []}
    stages = {"without": [], "with": []}
    contacts = {}
    with tempfile.TemporaryDirectory() as tmp:
        files = {}
        for key, flag in (("without", False), ("with", True)):
            files[key] = os.path.join(tmp, key + ".yaml")
            with open(files[key], "w") as f:
                f.write(world(flag, urdf))
        for r in range(a.repeats):
            for key in ("without", "with"):
                out = os.path.join(tmp, "%s_%d" % (key, r))
                subprocess.run([a.formsim, "run", files[key], "--out", out, "--progress", "off", "--threads", str(a.threads)],
                               check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                run = json.load(open(os.path.join(out, "run.json")))
                summ = json.load(open(os.path.join(out, "summary.json")))
                per[key].append(run["wall_time_s"] / (run["steps"] * ROBOTS) * 1e6)
                stages[key].append(run["stage_wall_time_s"])
                contacts[key] = summ["contacts"]["events"]
    med = {k: statistics.median(v) for k, v in per.items()}
    print("robots %d, obstacles %d, %g s at 240 Hz, --threads %d, %d repeats alternating" % (ROBOTS, OBSTACLES, DURATION_S, a.threads, a.repeats))
    for k in ("without", "with"):
        st = {s: statistics.median(x[s] for x in stages[k]) for s in ("physics", "proximity")}
        print("  %-7s obstacles: %.3f us per robot-step (median; runs: %s), physics %.2f s, proximity %.2f s, contact events %d"
              % (k, med[k], ", ".join("%.3f" % v for v in per[k]), st["physics"], st["proximity"], contacts[k]))
    print("  ratio with/without: %.3f (the issue asks <= 1.3)" % (med["with"] / med["without"]))


if __name__ == "__main__":
    main()
