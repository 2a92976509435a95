#!/usr/bin/env python3
"""A Go1 trot forward solved from its problem file, and its base height plotted.

    PYTHONPATH=build/python python3 examples/python/go1_trot.py [OUT_DIR]

Solves examples/go1_trot_forward.yaml (centroidal dynamics with full kinematics) and writes
OUT_DIR/go1_trot_base_height.png (default: the current folder).
"""
import os
import sys

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt

import galileo

here = os.path.dirname(os.path.abspath(__file__))
result = galileo.solve(os.path.join(here, "..", "go1_trot_forward.yaml"))
print(result)
if not result.converged:
    sys.exit(f"the trot did not converge: {result.status} ({result.message})")

fig, ax = plt.subplots(figsize=(7, 3))
for k, phase in enumerate(result.dense):
    ax.plot(phase.time, phase.state("pz"), color=f"C{k % 2}", label=phase.name if k < 2 else None)
ax.set_xlabel("t (s)")
ax.set_ylabel("base height pz (m)")
ax.set_title(f"Go1 trot: {result.iterations} iterations, {result.wall_time_s:.2f} s")
ax.legend(title="phases alternate")
pz = [v for p in result.dense for v in p.state("pz")]
print(f"base height from {min(pz):.4f} to {max(pz):.4f} m over {len(result.phases)} phases")
out = sys.argv[1] if len(sys.argv) > 1 else "."
os.makedirs(out, exist_ok=True)
fig.savefig(os.path.join(out, "go1_trot_base_height.png"), dpi=120, bbox_inches="tight")
print("wrote", os.path.join(out, "go1_trot_base_height.png"))
