#!/usr/bin/env python3
"""The brachistochrone built in Python, solved, and drawn against the analytic cycloid.

    PYTHONPATH=build/python python3 examples/python/brachistochrone.py [OUT_DIR]

The fastest frictionless descent from (0, 0) to (2, 2) (y down) under g = 9.8 is a cycloid,
tf* = 0.824759143157 s. Writes OUT_DIR/brachistochrone.png (default: the current folder).
"""
import math
import os
import sys

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import galileo

problem = galileo.Problem("brachistochrone")
problem["solver"] = {"tolerance": 1e-12, "constraint_tolerance": 1e-12}
problem.add_phase(
    "descent",
    dynamics={"type": "brachistochrone", "g": 9.8},
    segments=4,
    degree=8,
    duration={"lower": 0.1, "upper": 5.0, "guess": 1.0},
    initial_state=[0, 0, 0],
    final_state=[2, 2, None],  # v(tf) free
    control_bounds={"lower": [-3.2], "upper": [3.2]},
    guess={"state": [[0, 0, 0], [2, 2, 6]], "control": [[1.5], [0.5]]},
    terminal_cost={"type": "duration"},  # minimize tf
)
result = galileo.solve(problem)
print(result)
descent = result.dense[0]
print(f"tf = {result.durations[0]:.12f} s (analytic 0.824759143157)")

# The cycloid x = r (a - sin a), y = r (1 - cos a) through (2, 2): a_f solves
# (a - sin a) / (1 - cos a) = 1 (bisection; the left side grows with a on (0, 2 pi)).
lo, hi = 1e-6, 2 * math.pi - 1e-6
for _ in range(200):
    mid = 0.5 * (lo + hi)
    lo, hi = (mid, hi) if (mid - math.sin(mid)) / (1 - math.cos(mid)) < 1 else (lo, mid)
r = 2 / (1 - math.cos(lo))
a = np.linspace(0, lo, 200)

fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(r * (a - np.sin(a)), r * (1 - np.cos(a)), "k-", lw=3, alpha=0.3, label="cycloid")
ax.plot(descent.state("x"), descent.state("y"), "C0-", label="galileo (dense)")
ax.plot(result.phases[0].state("x"), result.phases[0].state("y"), "C0o", ms=3, label="nodes")
ax.invert_yaxis()
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m, down)")
ax.set_title(f"brachistochrone: tf = {result.durations[0]:.9f} s")
ax.legend()
out = sys.argv[1] if len(sys.argv) > 1 else "."
os.makedirs(out, exist_ok=True)
fig.savefig(os.path.join(out, "brachistochrone.png"), dpi=120, bbox_inches="tight")
print("wrote", os.path.join(out, "brachistochrone.png"))
