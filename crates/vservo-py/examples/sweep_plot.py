"""Sweep the initial rotation about the optical axis of the built-in
4-point IBVS and plot the iterations to convergence (matplotlib optional).

    python sweep_plot.py [out.png]
"""
import sys

import numpy as np

import vservo as vs

scenario = vs.Scenario.builtin("ibvs-4-points")
angles = np.arange(0, 181, 10)
poses = [vs.Pose([0.0, 0.0, 1.0], [0.0, 0.0, np.radians(a)]) for a in angles]
summary = vs.sweep_arrays(vs.sweep(scenario, poses))
for a, outcome, n in zip(angles, summary["outcome"], summary["iterations"]):
    print(f"{a:5.0f} deg  {outcome:18s} {n:5d} iterations")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: skipping the plot (pip install matplotlib)")
    sys.exit(0)

ok = summary["converged"]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(angles[ok], summary["iterations"][ok], "o-", label="converged")
ax.plot(angles[~ok], summary["iterations"][~ok], "x", color="red", label="not converged")
ax.set_xlabel("initial rotation about the optical axis (deg)")
ax.set_ylabel("iterations")
ax.set_title("IBVS, 4 points, L = current")
ax.legend()
out = sys.argv[1] if len(sys.argv) > 1 else "sweep.png"
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
