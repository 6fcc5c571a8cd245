"""Runs the paper's world (Liu et al. 2016, section 5: three robots in Bullet, Nash DMPC on EKF
estimates) from Python and plots the separations of its formation edges with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/paper_separations.py [--out DIR] [--png FILE]

Writes the run directory (default: a temporary folder) and the plot (default DIR/separations.png), and
prints each edge's final error and settle time.
"""
import argparse
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import formsim  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default=formsim.shipped_world("paper_three_robots"))
    ap.add_argument("--out", default=None, help="run directory (default: a temporary folder)")
    ap.add_argument("--png", default=None, help="the plot (default: OUT/separations.png)")
    a = ap.parse_args()
    formsim.set_log_level("warn")  # formsim's [info] lines (URDF summaries, DMPC checks) off stderr
    out = a.out or tempfile.mkdtemp(prefix="formsim_paper_")
    png = a.png or os.path.join(out, "separations.png")

    run = formsim.run(a.world, out=out)
    f = run.formation  # one row per edge per record tick: t, edge, i, j, s_ij, desired, error
    names = run.summary["edges"]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for e, info in enumerate(names):
        rows = f[f["edge"] == e]
        label = f"{info['i']}-{info['j']}"
        top.plot(rows["t"], rows["s_ij"], label=f"s {label}")
        top.plot(rows["t"], rows["desired"], "--", color="grey")
        bottom.plot(rows["t"], 1e3 * np.asarray(rows["error"]), label=label)
    top.set_ylabel("separation on the base path [m]")
    bottom.set_ylabel("error [mm]")
    bottom.set_xlabel("t [s]")
    bottom.set_ylim(-20, 20)
    for ax in (top, bottom):
        ax.grid(True)
        ax.legend()
    fig.suptitle(f"{run.summary['world']}: formation separations ({run.summary['controller']['type']})")
    fig.savefig(png, dpi=100)
    for info in names:
        fe = info["formation_error_m"]
        print(f"{info['i']}-{info['j']}: final error {1e3 * fe['final']:.2f} mm, settled at {fe['settle_time_s']:.2f} s")
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
