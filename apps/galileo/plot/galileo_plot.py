#!/usr/bin/env python3
"""Figures of a Galileo run, for `galileo plot DIR` (docs/plots-and-viewer.md).

A `galileo solve --out DIR` folder gives states.*, controls.* and constraints.*; a
`galileo mpc --out DIR` folder gives base.*, forces.*, feet.* and timing.*. Each figure is
written as SVG and PNG through a temporary file and a rename.

Exit codes: 0 written; 2 bad input; 3 matplotlib cannot be imported (galileo then tries the
next interpreter).
"""
import argparse
import csv
import json
import math
import os
import re
import sys

EXIT_BAD_INPUT = 2
EXIT_NO_MATPLOTLIB = 3
MAX_PANELS = 60  # per figure: beyond that a figure stops being readable
TITLE_BAND = 0.3  # inches above the panels


class BadInput(Exception):
    pass


def number(text, where):
    if text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise BadInput(f"{where}: expected a number, got '{text}'") from None


def read_csv(path):
    """The header and the rows of a CSV file, each row checked against the header's width."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise BadInput(f"cannot read '{path}': {e.strerror}") from None
    if not rows:
        raise BadInput(f"{path}: empty, expected a header line")
    header = rows[0]
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise BadInput(f"{path}:{i}: {len(row)} fields, the header has {len(header)}")
    return header, rows[1:]


def columns(path, text_columns=()):
    """A CSV file as {column: list}, numbers as floats except the text_columns."""
    header, rows = read_csv(path)
    out = {}
    for k, name in enumerate(header):
        if name in text_columns:
            out[name] = [r[k] for r in rows]
        else:
            out[name] = [number(r[k], f"{path}:{i + 2}: column '{name}'") for i, r in enumerate(rows)]
    return out


def require(table, path, keys, what):
    for key in keys:
        if key not in table:
            raise BadInput(f"{path}: no column '{key}': {what}")


def grid(plt, count, title, width=4.2, height=2.5):
    cols = min(3, count)
    rows = (count + cols - 1) // cols
    size = (max(width * cols, 8.0), height * rows + TITLE_BAND)
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False)
    fig.suptitle(title, x=0.01, ha="left")
    fig.galileo_top = TITLE_BAND / size[1]  # the band kept for the title and the legend
    flat = [a for row in axes for a in row]
    for a in flat[count:]:
        a.set_visible(False)
    return fig, flat[:count]


def time_axes(ax):
    """The look every time panel shares."""
    ax.set_xlabel("t [s]", fontsize=8)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)


def mask_of(log, column, k):
    """Contact k of a log column of per-contact '0'/'1' strings, as booleans."""
    return [m[k] == "1" if k < len(m) else False for m in log[column]]


def figure_legend(fig, axes):
    """One legend for the figure, each label once, from whichever panels have it."""
    handles = {}
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(list(handles.values()), list(handles.keys()), loc="upper right", ncol=len(handles), fontsize=7)


def save(plt, fig, out_dir, stem, formats, written):
    fig.tight_layout(rect=(0, 0, 1, 1 - fig.galileo_top))
    for fmt in formats:
        path = os.path.join(out_dir, f"{stem}.{fmt}")
        tmp = f"{path}.tmp.{os.getpid()}"
        try:
            fig.savefig(tmp, format=fmt, dpi=100)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
        written.append(path)
    plt.close(fig)


# ---- galileo solve --out ----

def phase_slices(phase):
    """(phase index, first row, end row) for each run of equal phase numbers."""
    out, start = [], 0
    for i in range(1, len(phase) + 1):
        if i == len(phase) or phase[i] != phase[start]:
            out.append((int(phase[start]), start, i))
            start = i
    return out


def read_bounds(run_dir):
    """{(phase, column): (kind, lower, upper)} from bounds.csv, or None for older outputs."""
    path = os.path.join(run_dir, "bounds.csv")
    if not os.path.exists(path):
        return None
    b = columns(path, text_columns=("kind", "column"))
    require(b, path, ("phase", "kind", "column", "lower", "upper"), "not a galileo solve bounds.csv")
    return {(int(p), c): (k, lo, hi)
            for p, k, c, lo, hi in zip(b["phase"], b["kind"], b["column"], b["lower"], b["upper"])}


# Units of the legged models' columns, by name (docs/legged.md); other problems' columns have
# none the files say, and their panels are labelled by name alone.
UNIT_PATTERNS = [
    (re.compile(r"^L[xyz]$"), "kg m/s"),
    (re.compile(r"^K[xyz]$"), "kg m²/s"),
    (re.compile(r"^p[xyz]$"), "m"),
    (re.compile(r"^q[wxyz]$"), "1"),
    (re.compile(r"_f[xyz]$"), "N"),
    (re.compile(r"_t[xyz]$"), "N m"),
    (re.compile(r"_v[xyz]$"), "m/s"),
    (re.compile(r"_[xyz]$"), "m"),
    (re.compile(r"^v_.*_joint$"), "rad/s"),
    (re.compile(r"_joint$"), "rad"),
]


def unit_of(name):
    """The unit of a column or of a constraint row named 'what (unit)', or None."""
    m = re.search(r"\(([^()]*)\)$", name)
    if m:
        return m.group(1)
    for pattern, unit in UNIT_PATTERNS:
        if pattern.search(name):
            return unit
    return None


def value_axis(ax, name):
    """The y label: the name, with its unit where known."""
    unit = unit_of(name)
    ax.set_ylabel(f"[{unit}]" if unit else "value", fontsize=8)


def plot_variables(plt, names, coll, dense, bounds, title):
    fig, axes = grid(plt, len(names), title)
    starts = [coll["t"][s] for _, s, _ in phase_slices(coll["phase"])[1:]]
    for ax, name in zip(axes, names):
        for p, s, e in phase_slices(dense["phase"]):
            ax.plot(dense["t"][s:e], dense[name][s:e], color="C0", lw=1.2, label="interpolated" if p == 0 else None)
        ax.plot(coll["t"], coll[name], "o", color="C0", ms=2.5, label="collocation points")
        for p, s, e in phase_slices(coll["phase"]):
            _, lo, hi = (bounds or {}).get((p, name), (None, -math.inf, math.inf))
            t0, t1 = coll["t"][s], coll["t"][e - 1]
            for v in (lo, hi):
                if math.isfinite(v):
                    ax.hlines(v, t0, t1, colors="C3", linestyles="--", lw=1, label="bound")
        for t in starts:
            ax.axvline(t, color="0.6", ls=":", lw=1)
        ax.set_title(name, fontsize=10)
        value_axis(ax, name)
        time_axes(ax)
    figure_legend(fig, axes)
    return fig


def short_name(term):
    """'linear at f.yaml:12:9: phases[0]...' -> 'linear (f.yaml:12)'; a term a gait schedule
    wrote ('legged_contact at schedule.phases[3]...') -> its type, shared by every phase."""
    kind, _, where = term.partition(" at ")
    parts = os.path.basename(where.split(": ")[0]).split(":")
    return f"{kind} ({parts[0]}:{parts[1]})" if len(parts) >= 2 else kind


def plot_constraints(plt, c):
    # A panel per term and row; a schedule's terms (one per phase) share theirs, each phase's
    # points against that phase's bounds.
    # Rows are named by what they constrain where the file says (its `name` column): a gait's
    # phases lay their rows out differently, and the same name is the same quantity.
    panels = {}
    named = "name" in c
    for i, term in enumerate(c["constraint"]):
        row = c["name"][i] if named else f"row {int(c['row'][i])}"
        panels.setdefault((short_name(term), row), []).append(i)
    keys = sorted(panels)
    title = "path constraints at the points where they are enforced"
    if len(keys) > MAX_PANELS:
        title += f" (the first {MAX_PANELS} of {len(keys)} rows)"
        keys = keys[:MAX_PANELS]
    fig, axes = grid(plt, len(keys), title)
    for ax, key in zip(axes, keys):
        by_phase = {}
        for i in panels[key]:
            by_phase.setdefault(c["phase"][i], []).append(i)
        for idx in by_phase.values():  # lines break between phases: their rows may differ
            t = [c["t"][i] for i in idx]
            ax.plot(t, [c["value"][i] for i in idx], "o-", color="C0", ms=2.5, lw=1, label="value")
            for bound in ("lower", "upper"):
                v = [c[bound][i] if math.isfinite(c[bound][i]) else math.nan for i in idx]
                if any(math.isfinite(x) for x in v):
                    ax.plot(t, v, "--", color="C3", lw=1, label="bound")
        ax.set_title(f"{key[0]}: {re.sub(r' [(][^()]*[)]$', '', key[1])}", fontsize=9)
        value_axis(ax, key[1])
        time_axes(ax)
    figure_legend(fig, axes)
    return fig


def plot_costates(plt, c, title):
    names = [n for n in c if n not in ("phase", "t")]
    fig, axes = grid(plt, min(len(names), MAX_PANELS), title)
    for ax, name in zip(axes, names):
        for p, s, e in phase_slices(c["phase"]):
            ax.plot(c["t"][s:e], c[name][s:e], "o-", color="C0", ms=2.5, lw=1)
        ax.set_title("H = L + lambda' f" if name == "hamiltonian" else name, fontsize=10)
        time_axes(ax)
    return fig


def solve_figures(run_dir):
    """The figures of a solve folder, as (name, draw(plt) -> figure), its files read and checked."""
    coll = columns(os.path.join(run_dir, "trajectory.csv"))
    require(coll, os.path.join(run_dir, "trajectory.csv"), ("phase", "t"), "not a galileo solve trajectory")
    dense_path = os.path.join(run_dir, "trajectory_dense.csv")
    dense = columns(dense_path) if os.path.exists(dense_path) else coll
    names = [n for n in coll if n not in ("phase", "t")]
    bounds = read_bounds(run_dir)
    problem = "solve"
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        problem = load_summary(summary).get("problem") or problem
    if bounds is None:
        groups = [("trajectory", names)]
    else:
        kinds = {c: k for (_, c), (k, _, _) in bounds.items()}
        groups = [("states", [n for n in names if kinds.get(n) == "state"]),
                  ("controls", [n for n in names if kinds.get(n) == "control"])]
    figures = [(stem, lambda plt, g=group, stem=stem: plot_variables(plt, g[:MAX_PANELS], coll, dense, bounds,
                                                                   f"{problem}: {stem}"))
               for stem, group in groups if group]
    cpath = os.path.join(run_dir, "constraints.csv")
    if os.path.exists(cpath):
        c = columns(cpath, text_columns=("constraint", "name"))
        require(c, cpath, ("phase", "t", "constraint", "row", "value", "lower", "upper"),
                "not a galileo solve constraints.csv")
        if c["t"]:
            figures.append(("constraints", lambda plt: plot_constraints(plt, c)))
    lpath = os.path.join(run_dir, "costates.csv")
    if os.path.exists(lpath):
        lam = columns(lpath)
        require(lam, lpath, ("phase", "t", "hamiltonian"), "not a galileo solve costates.csv")
        if lam["t"]:
            figures.append(("costates", lambda plt: plot_costates(
                plt, lam, f"{problem}: costates and Hamiltonian at the collocation points")))
    return figures


# ---- galileo mpc --out ----

def feet_of(header):
    """The contacts, from the plan_<foot>_fx columns, in log order."""
    return [n[len("plan_"):-len("_fx")] for n in header if n.startswith("plan_") and n.endswith("_fx")]


def heading_frame(log):
    """Forward and lateral base velocity in the base's heading frame, and the world yaw rate."""
    fwd, lat, yaw_rate = [], [], []
    for i in range(len(log["t"])):
        w, x, y, z = (log[k][i] for k in ("qw", "qx", "qy", "qz"))
        h = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        vx, vy = log["vx"][i], log["vy"][i]
        fwd.append(math.cos(h) * vx + math.sin(h) * vy)
        lat.append(-math.sin(h) * vx + math.cos(h) * vy)
        # MuJoCo's free-joint angular velocity is in the base frame: the world z row of R.
        wx, wy, wz = log["wx"][i], log["wy"][i], log["wz"][i]
        yaw_rate.append(2 * (x * z - w * y) * wx + 2 * (y * z + w * x) * wy + (1 - 2 * (x * x + y * y)) * wz)
    return fwd, lat, yaw_rate


def shade(ax, t, mask, color, alpha, label, band=None):
    """Spans of t where mask is true; band=(y0, y1) in axes fractions draws a strip instead."""
    start = None
    for i in range(len(t) + 1):
        on = i < len(t) and mask[i]
        if on and start is None:
            start = i
        elif not on and start is not None:
            end = t[i] if i < len(t) else t[-1]
            if band is None:
                ax.axvspan(t[start], end, color=color, alpha=alpha, lw=0, label=label)
            else:
                ax.axvspan(t[start], end, ymin=band[0], ymax=band[1], color=color, alpha=alpha, lw=0, label=label)
            label, start = None, None


def plot_base(plt, log, name):
    t = log["t"]
    fwd, lat, yaw_rate = heading_frame(log)
    fig, axes = grid(plt, 4, f"{name}: base against the command", width=5.5, height=2.6)
    ax = axes[0]
    ax.plot(t, log["base_z"], label="base")
    ax.plot(t, log["plan_base_z"], "--", label="plan")
    if any(math.isfinite(v) for v in log.get("cmd_height", [])):
        ax.plot(t, log["cmd_height"], ":", color="k", label="command")
    ax.set_title("base height [m]", fontsize=10)
    for ax, title, value, key in ((axes[1], "forward velocity [m/s]", fwd, "cmd_forward"),
                                  (axes[2], "lateral velocity [m/s]", lat, "cmd_lateral"),
                                  (axes[3], "yaw rate [rad/s]", yaw_rate, "cmd_yaw_rate")):
        ax.plot(t, value, label="base")
        if key in log:
            ax.plot(t, log[key], ":", color="k", lw=1.5, label="command")
        ax.set_title(title, fontsize=10)
    for ax in axes:
        time_axes(ax)
        ax.legend(fontsize=7)
    return fig


def plot_forces(plt, log, feet, name):
    t = log["t"]
    fig, axes = grid(plt, len(feet), f"{name}: planned contact forces, planned stance shaded", width=5, height=2.6)
    for k, (ax, foot) in enumerate(zip(axes, feet)):
        stance = mask_of(log, "stance", k)
        shade(ax, t, stance, "C2", 0.15, "planned stance")
        if "contact" in log:
            touch = mask_of(log, "contact", k)
            shade(ax, t, touch, "k", 0.5, "touching (MuJoCo)", band=(0.96, 1.0))
        for axis, color in (("fx", "C0"), ("fy", "C1"), ("fz", "C3")):
            ax.plot(t, log[f"plan_{foot}_{axis}"], color=color, lw=1.2, label=axis)
        ax.set_title(f"{foot} [N]", fontsize=10)
        time_axes(ax)
    figure_legend(fig, axes)
    return fig


def plot_feet(plt, log, feet, name):
    t = log["t"]
    fig, axes = grid(plt, len(feet), f"{name}: foot heights", width=5, height=2.4)
    for k, (ax, foot) in enumerate(zip(axes, feet)):
        stance = mask_of(log, "stance", k)
        shade(ax, t, stance, "C2", 0.15, "planned stance")
        ax.plot(t, log[f"{foot}_z"], label="measured")
        ax.plot(t, log[f"plan_{foot}_z"], "--", label="plan")
        ax.set_title(f"{foot} z [m]", fontsize=10)
        time_axes(ax)
    figure_legend(fig, axes)
    return fig


def plot_timing(plt, log, summary, name):
    t = log["t"]
    fig, axes = grid(plt, 2, f"{name}: solve times", width=6, height=2.6)
    for ax, key, scale, title, stats in ((axes[0], "mpc_ms", 1.0, "MPC solve [ms] (the last one)", "mpc_solve_ms"),
                                         (axes[1], "wbc_us", 1e-3, "WBC tick [ms]", "wbc_solve_ms")):
        ax.step(t, [v * scale for v in log[key]], where="post", lw=1, label="log")
        s = summary.get(stats)
        s = s if isinstance(s, dict) else {}
        for stat, style in (("median", "--"), ("p95", ":")):
            if isinstance(s.get(stat), (int, float)):
                ax.axhline(s[stat], color="C3", ls=style, lw=1, label=f"{stat} {s[stat]:.3g} ms")
        ax.set_title(title, fontsize=10)
        time_axes(ax)
        ax.legend(fontsize=7)
    return fig


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise BadInput(f"cannot read '{path}': {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}:{e.lineno}:{e.colno}: not JSON: {e.msg}") from None


def load_summary(path):
    """A run's summary.json: a JSON object, or BadInput."""
    summary = load_json(path)
    if not isinstance(summary, dict):
        raise BadInput(f"{path}: not a galileo summary (a JSON object expected, got {type(summary).__name__})")
    return summary


def mpc_figures(run_dir):
    """The figures of an mpc folder, as (name, draw(plt) -> figure), its files read and checked."""
    path = os.path.join(run_dir, "log.csv")
    log = columns(path, text_columns=("stance", "contact"))
    require(log, path, ("t", "base_z", "qw", "qx", "qy", "qz", "vx", "vy", "wx", "wy", "wz", "plan_base_z",
                        "stance", "mpc_ms", "wbc_us"), "not a galileo mpc log")
    if not log["t"]:
        raise BadInput(f"{path}: no rows after the header")
    summary_path = os.path.join(run_dir, "summary.json")
    summary = load_summary(summary_path) if os.path.exists(summary_path) else {}
    name = summary.get("scenario") or os.path.basename(os.path.abspath(run_dir))
    feet = feet_of(list(log))
    for foot in feet:
        require(log, path, [f"{p}{foot}_{a}" for p in ("", "plan_") for a in ("x", "y", "z")], "not a galileo mpc log")
    figures = [("base", lambda plt: plot_base(plt, log, name))]
    if feet:
        figures.append(("forces", lambda plt: plot_forces(plt, log, feet, name)))
        figures.append(("feet", lambda plt: plot_feet(plt, log, feet, name)))
    figures.append(("timing", lambda plt: plot_timing(plt, log, summary, name)))
    return figures


def swept_axis(results):
    """The swept value of each case as a number, and its label: the first override that differs
    between cases (a list's first differing entry), else the case's index."""
    rows = [r.get("overrides") or [] for r in results]
    for k in range(min(len(o) for o in rows) if rows else 0):
        texts = [o[k] for o in rows]
        if len(set(texts)) < 2:
            continue
        key = texts[0].split("=", 1)[0]
        values = [t.split("=", 1)[1] for t in texts]
        try:
            return [float(v) for v in values], key
        except ValueError:
            pass
        lists = [v.strip("[]").split(",") for v in values]
        for i in range(min(len(parts) for parts in lists)):
            try:
                column = [float(parts[i]) for parts in lists]
            except ValueError:
                continue
            if len(set(column)) > 1:
                return column, f"{key}[{i}]"
    return list(range(len(results))), "case"


def plot_batch(plt, results, name):
    x, label = swept_axis(results)
    fig, axes = grid(plt, 3, f"{name}: {len(results)} cases")
    series = [("objective", "objective"), ("iterations", "iterations"), ("solve_time_s", "solve time (s)")]
    for ax, (key, title) in zip(axes, series):
        done = [(xi, r[key]) for xi, r in zip(x, results)
                if r.get(key) is not None and r.get("status") in ("success", "acceptable")]
        other = [(xi, r[key]) for xi, r in zip(x, results)
                 if r.get(key) is not None and r.get("status") not in ("success", "acceptable")]
        if done:
            ax.plot(*zip(*sorted(done)), "o-", color="C0", label="converged")
        if other:
            ax.plot(*zip(*sorted(other)), "x", color="C3", label="not converged")
        ax.set_xlabel(label)
        ax.set_title(title)
    figure_legend(fig, axes)
    return fig


def batch_figures(run_dir):
    """The figures of a galileo batch folder, from its results.json."""
    path = os.path.join(run_dir, "results.json")
    results = load_json(path)
    if not isinstance(results, list) or not all(isinstance(r, dict) for r in results):
        raise BadInput(f"{path}: not a galileo batch table (a JSON list of cases expected)")
    if not results:
        raise BadInput(f"{path}: no cases")
    name = os.path.basename(os.path.abspath(run_dir))
    return [("batch", lambda plt: plot_batch(plt, results, name))]


def main(argv):
    parser = argparse.ArgumentParser(prog="galileo plot", description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="a galileo solve, mpc or batch --out folder")
    parser.add_argument("--out", help="where the figures go (default: DIR/plots)")
    parser.add_argument("--format", default="svg,png", help="comma-separated: svg, png, pdf (default svg,png)")
    args = parser.parse_args(argv)
    formats = [f.strip() for f in args.format.split(",") if f.strip()]
    try:
        # Everything read and checked before matplotlib loads, which takes most of a second.
        for f in formats:
            if f not in ("svg", "png", "pdf"):
                raise BadInput(f"--format: unknown format '{f}' (svg, png or pdf)")
        run_dir = args.dir
        if not os.path.isdir(run_dir):
            raise BadInput(f"run folder '{run_dir}' does not exist")
        is_solve = os.path.exists(os.path.join(run_dir, "trajectory.csv"))
        is_mpc = os.path.exists(os.path.join(run_dir, "log.csv"))
        is_batch = os.path.exists(os.path.join(run_dir, "results.json"))
        if not (is_solve or is_mpc or is_batch):
            raise BadInput(f"'{run_dir}' holds no known outputs: expected trajectory.csv (galileo solve --out),"
                           " log.csv (galileo mpc --out) or results.json (galileo batch --out)")
        figures = ((solve_figures(run_dir) if is_solve else []) + (mpc_figures(run_dir) if is_mpc else [])
                   + (batch_figures(run_dir) if is_batch else []))
    except BadInput as e:
        print(f"galileo plot: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        if not os.environ.get("GALILEO_PLOT_QUIET_PROBE"):
            print(f"galileo plot: error: matplotlib cannot be imported by {sys.executable}: {e}"
                  " (Debian: apt-get install python3-matplotlib)", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB
    matplotlib.rcParams["svg.hashsalt"] = "galileo"  # the same figure gives the same file
    matplotlib.rcParams["axes.titlepad"] = 14  # above a y axis's offset ("1e-9"), not over it
    out_dir = args.out or os.path.join(run_dir, "plots")
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        print(f"galileo plot: error: output folder '{out_dir}' cannot be created: {e.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    written = []
    for stem, draw in figures:
        save(plt, draw(plt), out_dir, stem, formats, written)
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as e:  # a file we failed to check: a message, not a traceback
        print(f"galileo plot: error: {type(e).__name__}: {e} (while reading or drawing the run's files)",
              file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
