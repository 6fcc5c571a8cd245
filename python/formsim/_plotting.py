"""Plot helpers over a read_run() result (matplotlib; the Agg backend when no display is set)."""
import os


def separations_figure(run, path=None):
    """The separation s_ij of every formation edge against time, with its desired value; saved as a PNG
    at `path` if given. Returns the matplotlib Figure."""
    import matplotlib
    if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    f = run.formation
    edges = np.unique(np.asarray(f["edge"]))
    fig, ax = plt.subplots(figsize=(8, 4))
    for e in edges:
        rows = np.asarray(f["edge"]) == e
        t = np.asarray(f["t"])[rows]
        ax.plot(t, np.asarray(f["s_ij"])[rows], label=f"edge {e}: s_ij")
        ax.plot(t, np.asarray(f["desired"])[rows], "--", label=f"edge {e}: desired")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("separation on the base path [m]")
    ax.legend()
    ax.grid(True)
    if path is not None:
        fig.savefig(os.fspath(path), dpi=100)
        plt.close(fig)
    return fig
