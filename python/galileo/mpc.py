"""galileo.mpc: legged scenarios run closed loop (the MPC, the whole-body controller, MuJoCo)
as ``galileo mpc`` runs them (docs/mpc.md), with the log as NumPy arrays (docs/python.md)."""

from __future__ import annotations

import copy
import csv
import io
import json
import os
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from . import _core
from .problem import flow, to_yaml_text
from .result import PhaseResult

PathLike = Union[str, "os.PathLike[str]"]


class Run:
    """A finished scenario run: ``status`` ("completed", "fell", "simulation_unstable",
    "interrupted", "incomplete"), ``summary`` (summary.json as a dict) and ``log``, log.csv's
    columns by name: float64 arrays of shape (steps,), but ``stance`` and ``contact`` (one
    '0'/'1' character per contact, in the scenario's order) as arrays of str."""

    def __init__(self, d: Dict[str, Any]) -> None:
        self.status: str = d["status"]
        self.exit_code: int = d["exit_code"]
        self._summary_json: str = d["summary_json"]
        self._log_csv: str = d["log_csv"]
        self.summary: Dict[str, Any] = json.loads(self._summary_json)
        self.log: Dict[str, np.ndarray] = _columns(self._log_csv)
        self.fell: bool = bool(self.summary["fell"])
        self.simulated_s: float = float(self.summary["simulated_s"])

    @property
    def time(self) -> np.ndarray:
        """log["t"]: the simulated time of each row."""
        return self.log["t"]

    @property
    def columns(self) -> List[str]:
        return list(self.log)

    def write(self, out: PathLike) -> None:
        """Writes the folder ``galileo mpc --out`` writes (log.csv, summary.json), whole or not
        at all; ``galileo plot`` and ``galileo view`` read it."""
        _core.write_files(os.fspath(out), {"log.csv": self._log_csv,
                                          "summary.json": self._summary_json})

    def __repr__(self) -> str:
        return (f"<galileo.mpc.Run {self.status}: {self.simulated_s:.2f} s simulated, "
                f"{len(self.time)} rows, {self.summary['mpc_updates']} MPC updates>")


def _columns(text: str) -> Dict[str, np.ndarray]:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    cols: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        values = [r[j] for r in body]
        if name in ("stance", "contact"):
            cols[name] = np.array(values, dtype=str)
        else:
            cols[name] = np.array([float(v) if v else np.nan for v in values], dtype=np.float64)
    return cols


def _source(scenario: Union[PathLike, Dict[str, Any]], overrides: Optional[Dict[str, Any]],
            base_dir: Optional[PathLike]) -> "_core.Source":
    if not _core.has_mpc:
        raise _core.Error("this build of galileo has no MPC (it needs MuJoCo: libmujoco-dev)")
    source = _core.Source()
    if isinstance(scenario, dict):
        data = copy.deepcopy(scenario)
        source.text = to_yaml_text(data)
        source.name = str(data.get("name", "scenario"))
        source.base_dir = os.fspath(base_dir) if base_dir is not None else os.getcwd()
    else:
        source.path = os.fspath(scenario)
    if overrides is not None and not isinstance(overrides, dict):
        raise _core.Error(f"overrides must be a dict {{key path: value}}, not {type(overrides).__name__}")
    source.overrides = [f"{k}={flow(v)}" for k, v in (overrides or {}).items()]
    return source


def run(scenario: Union[PathLike, Dict[str, Any]], duration: Optional[float] = None,
        backend: Optional[str] = None, *, overrides: Optional[Dict[str, Any]] = None,
        base_dir: Optional[PathLike] = None,
        on_status: Optional[Callable[[str], None]] = None,
        controller: Optional[Callable[["Mpc", float, np.ndarray, Dict[str, float]], None]] = None
        ) -> Run:
    """Runs a scenario (a file's path, or a dict of a scenario file's keys) as
    ``galileo mpc`` does.

    duration: simulated seconds instead of the scenario's (``--duration``).
    backend: the MPC's NLP backend instead of mpc.backend (``--backend``).
    overrides: {key path: value} set in the scenario before it is read ({"mpc.rate": 100}).
    base_dir: for a dict, the folder its relative paths (robot.model) start from (default:
        the current folder).
    on_status: called with the run's one-line state about every 0.1 s of simulated time.
    controller: called at each MPC tick instead of the MPC's own update, as
        ``controller(mpc, t, x, command)``: the running MPC (a galileo.mpc.Mpc, valid during
        the run), the time, the measured state and the command in force ({forward, lateral,
        yaw_rate, height, heading}); it calls ``mpc.update(t, x, **command)`` (or changes
        them, or skips the update: the plan holds). The preparation ahead is then off.

    Bad input raises galileo.Error with the command line's message; the run releases the GIL,
    and Ctrl-C ends it with status "interrupted".
    """
    from . import _plugin_paths
    source = _source(scenario, overrides, base_dir)
    step = None
    if controller is not None:
        def step(core: "_core.Mpc", t: float, x: np.ndarray, command: Dict[str, float]) -> None:
            controller(Mpc._borrowed(core), t, x, command)
    return Run(_core.run_scenario(source, duration, backend or "", on_status, step,
                                  list(_plugin_paths)))


class Plan:
    """An MPC plan: made at ``t0``; ``phase_start`` (phases + 1,) the phases' absolute start
    times and the horizon's end; ``stance`` (phases, contacts) bool, the contacts in stance per
    phase, in the scenario's order (robot.feet, then robot.soles); ``phases`` one PhaseResult
    per phase at dense samples, absolute times; ``summary`` the update that returned it."""

    def __init__(self, d: Dict[str, Any], summary: Optional[Dict[str, Any]] = None) -> None:
        #: The update that returned this plan: {status, message, iterations, objective, used,
        #: skipped, build_s, total_s, prepared, prepare_s}; None for Mpc.plan.
        self.summary: Optional[Dict[str, Any]] = summary
        self.valid: bool = d["valid"]
        self.t0: float = d["t0"]
        self.first_number: int = d["first_number"]
        self.phase_start: np.ndarray = d["phase_start"]
        self.stance: np.ndarray = d["stance"]
        self.phases: List[PhaseResult] = [PhaseResult(p) for p in d["phases"]]

    def __repr__(self) -> str:
        return (f"<galileo.mpc.Plan from t0 = {self.t0:.4f} s: {len(self.phases)} phases "
                f"to {self.phase_start[-1]:.4f} s>" if self.valid else "<galileo.mpc.Plan: none>")


def _command(forward: float, lateral: float, yaw_rate: float, height: float,
             heading: float) -> "_core.MpcCommand":
    c = _core.MpcCommand()
    c.forward, c.lateral, c.yaw_rate, c.height, c.heading = (
        forward, lateral, yaw_rate, height, heading)
    return c


class Mpc:
    """A scenario's MPC (docs/mpc.md: the gait, the horizon, the planner, the backend), stepped
    from Python to close the loop in a simulator of one's own:

        mpc = galileo.mpc.Mpc("examples/scenarios/go1_stand.yaml")
        x = mpc.initial_state()              # or mpc.planner_state(qpos, qvel) from MuJoCo's
        plan = mpc.update(0.0, x, forward=0.3)   # plan.summary: the update's
        x_ref, u_ref, stance = mpc.sample(0.01)   # what to track at t = 0.01

    The state is the planner's (``state_names``): for the single rigid body, momentum about
    the CoM, the CoM, the base quaternion (w, x, y, z) and the feet; for ``centroidal`` the
    momentum and MuJoCo's qpos. The controls are the contact forces (wrenches for soles) and,
    for ``centroidal``, joint velocities (``control_names``)."""

    def __init__(self, scenario: Union[PathLike, Dict[str, Any]], backend: Optional[str] = None,
                 *, overrides: Optional[Dict[str, Any]] = None,
                 base_dir: Optional[PathLike] = None) -> None:
        from . import _plugin_paths
        self._mpc = _core.Mpc(_source(scenario, overrides, base_dir), backend or "",
                              list(_plugin_paths))
        self.num_contacts: int = self._mpc.num_feet()
        self.why_not: str = ""

    @classmethod
    def _borrowed(cls, core: "_core.Mpc") -> "Mpc":
        """A running scenario's MPC, for its controller (run(controller=...))."""
        m = cls.__new__(cls)
        m._mpc = core
        m.num_contacts = core.num_feet()
        m.why_not = ""
        return m

    def initial_state(self) -> np.ndarray:
        """The planner's state at the model's home keyframe (where ``galileo mpc`` starts)."""
        return self._mpc.initial_state()

    def planner_state(self, qpos: Any, qvel: Any) -> np.ndarray:
        """The planner's state at MuJoCo's generalized positions and velocities (nq, nv):
        what ``galileo mpc`` measures each cycle."""
        return self._mpc.planner_state(np.asarray(qpos, dtype=float).tolist(),
                                       np.asarray(qvel, dtype=float).tolist())

    def update(self, t: float, x: Any, forward: float = 0.0, lateral: float = 0.0,
               yaw_rate: float = 0.0, height: float = float("nan"),
               heading: float = float("nan")) -> Plan:
        """Plans from the measured state `x` at time `t` (s, the gait clock's), for the command
        (m/s forward and lateral in the heading frame, rad/s; base height in m, NaN: the home
        pose's; the heading the path starts from, NaN: the measured one). Returns the plan to
        track from now on, with the update's ``summary``: ``used`` when the plan was replaced
        (else the last one holds), ``skipped`` when the current phase ends too soon to
        replan."""
        summary = self._mpc.update(float(t), np.asarray(x, dtype=float).tolist(),
                                   _command(forward, lateral, yaw_rate, height, heading), False)
        return Plan(self._mpc.plan(), summary)

    def prepare(self, t: float, forward: float = 0.0, lateral: float = 0.0,
                yaw_rate: float = 0.0, height: float = float("nan"),
                heading: float = float("nan")) -> bool:
        """The real-time iteration's first half (scenarios with ``mpc.real_time_iteration``,
        on ocp_sqp, after a first plan): prepares the update at time t from the plan's
        predicted state, before the measurement. Returns whether it did; ``why_not`` says why
        not."""
        prepared, self.why_not = self._mpc.prepare(
            float(t), _command(forward, lateral, yaw_rate, height, heading))
        return prepared

    def feedback(self, t: float, x: Any, forward: float = 0.0, lateral: float = 0.0,
                 yaw_rate: float = 0.0, height: float = float("nan"),
                 heading: float = float("nan")) -> Plan:
        """The second half: the prepared update's QP with the measured state (milliseconds
        less than ``update``); without a preparation for this t and these phases, a whole
        update. Returns the plan as ``update`` does; its ``summary["prepared"]`` tells which
        it was."""
        summary = self._mpc.update(float(t), np.asarray(x, dtype=float).tolist(),
                                   _command(forward, lateral, yaw_rate, height, heading), True)
        return Plan(self._mpc.plan(), summary)

    @property
    def plan(self) -> Plan:
        """The plan in use (the last update's that was used)."""
        return Plan(self._mpc.plan())

    def sample(self, t: float):
        """The plan at time t (clamped to its span): (state, control, stance per contact)."""
        x, u, stance = self._mpc.sample(float(t))
        return x, u, np.array(stance, dtype=bool)

    @property
    def state_names(self) -> List[str]:
        phases = self.plan.phases
        if not phases:
            raise _core.Error("the MPC has no plan yet: update() first")
        return phases[0].state_names

    @property
    def control_names(self) -> List[str]:
        phases = self.plan.phases
        if not phases:
            raise _core.Error("the MPC has no plan yet: update() first")
        return phases[0].control_names
