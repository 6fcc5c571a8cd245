"""Runs the paper's world twice - with the Nash DMPC (the world's own controller) and with the Python
controller of arc_follower.py - under the same physics, sensors and links, and prints a comparison.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compare_with_nash.py [WORLD] [--out DIR]

Both runs write a run directory (DIR/nash_dmpc, DIR/arc_follower; default a temporary folder).
"""
import argparse
import os
import sys
import tempfile
import time

import formsim

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from arc_follower import ArcFollower  # noqa: E402


def figures(run, wall):
    """The comparison's row for one run, from its summary.json."""
    s = run.summary
    edges = s["edges"]
    return {
        "controller": s["controller"]["type"],
        "settle [s]": " / ".join(_fmt(e["formation_error_m"]["settle_time_s"], "{:.2f}") for e in edges),
        "RMS last 10 s [mm]": " / ".join(f"{1e3 * e['formation_error_m']['rms_last_10s']:.1f}" for e in edges),
        "max |y_e| last 10 s [mm]": f"{1e3 * max(r['y_e_m']['max_last_10s'] for r in s['robots']):.1f}",
        "wheel sat. [ticks]": str(sum(r["saturated_ticks"] for r in s["robots"])),
        "verdict": s["verdict"]["status"],
        "wall [s]": f"{wall:.2f}",
    }


def _fmt(x, f):
    return "never" if x is None or x < 0 else f.format(x)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("world", nargs="?", default=formsim.shipped_world("paper_three_robots"))
    ap.add_argument("--out", default=None, help="folder for the two run directories")
    a = ap.parse_args()
    formsim.set_log_level("warn")  # formsim's [info] lines (URDF summaries, DMPC checks) off stderr
    out = a.out or tempfile.mkdtemp(prefix="formsim_compare_")
    world = formsim.load_world(a.world)
    rows = []
    for name, controller in (("nash_dmpc", None), ("arc_follower", ArcFollower)):
        t0 = time.perf_counter()
        run = formsim.run(world, out=os.path.join(out, name), controller=controller, name=name)
        rows.append(figures(run, time.perf_counter() - t0))
    keys = list(rows[0])
    width = max(len(k) for k in keys)
    print(f"{world.name}: {world.plant}, {len(world.robot_names)} robots, {world.duration:g} s  (runs in {out})")
    for k in keys:
        print(f"  {k:<{width}}  " + "".join(f"{r[k]:>20}" for r in rows))
    return 0 if all(r["verdict"] == "converged" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
