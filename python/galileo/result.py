"""galileo.Result: a solve's outcome with its trajectories as NumPy arrays (docs/python.md)."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _core


class PhaseResult:
    """One phase of a solution at its points: the phase start and the collocation points
    (``Result.phases``), or uniform samples of its interpolating polynomials (``Result.dense``).

    ``time`` has shape (n,); ``states`` (n, nx) in the state's ambient coordinates (a unit
    quaternion's four); ``controls`` (n, nu), the control polynomials' values at the points.
    ``costates`` (m, ndx) and ``hamiltonian`` (m,) at ``costate_time``, when the backend gave
    multipliers (else None). All arrays are float64.
    """

    def __init__(self, d: Dict[str, Any], costates: Optional[Dict[str, Any]] = None) -> None:
        self.name: str = d["name"]
        self.state_names: List[str] = list(d["state_names"])
        self.control_names: List[str] = list(d["control_names"])
        self.time: np.ndarray = d["time"]
        self.states: np.ndarray = d["states"]
        self.controls: np.ndarray = d["controls"]
        self.costate_names: List[str] = list(costates["names"]) if costates else []
        self.costate_time: Optional[np.ndarray] = costates["time"] if costates else None
        self.costates: Optional[np.ndarray] = costates["costates"] if costates else None
        self.hamiltonian: Optional[np.ndarray] = costates["hamiltonian"] if costates else None

    def state(self, name: str) -> np.ndarray:
        """One state's column by name."""
        return self.states[:, _index(self.state_names, name, "state", self.name)]

    def control(self, name: str) -> np.ndarray:
        """One control's column by name."""
        return self.controls[:, _index(self.control_names, name, "control", self.name)]

    def table(self) -> Dict[str, np.ndarray]:
        """Columns by name, as trajectory.csv has them: {"t": ..., state..., control...}
        (``pandas.DataFrame(phase.table())`` makes a data frame of it)."""
        cols: Dict[str, np.ndarray] = {"t": self.time}
        for j, n in enumerate(self.state_names):
            cols[n] = self.states[:, j]
        for j, n in enumerate(self.control_names):
            cols[n] = self.controls[:, j]
        return cols

    def __repr__(self) -> str:
        return (f"<galileo.PhaseResult '{self.name}': {len(self.time)} points, "
                f"{len(self.state_names)} states, {len(self.control_names)} controls>")


def _index(names: List[str], name: str, kind: str, phase: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise KeyError(f"phase '{phase}' has no {kind} '{name}' (its {kind}s: "
                       f"{', '.join(names) or 'none'})") from None


class Result:
    """What ``galileo.solve`` returns: the summary ``galileo solve`` writes to summary.json,
    and the solution's trajectories."""

    def __init__(self, solution: "_core.Solution") -> None:
        self._solution = solution
        self._summary: Dict[str, Any] = json.loads(solution.summary_json())
        costates = {c["name"]: c for c in solution.costates()}
        self.phases: List[PhaseResult] = [PhaseResult(d, costates.get(d["name"]))
                                          for d in solution.phases()]
        self.dense: List[PhaseResult] = [PhaseResult(d) for d in solution.dense_phases()]
        s = self._summary
        self.status: str = s["status"]
        self.message: str = s["message"]
        self.objective: float = _number(s["objective"])
        self.iterations: int = int(s["iterations"])
        self.max_constraint_violation: float = _number(s["max_constraint_violation"])
        self.wall_time_s: float = float(s["wall_time_s"])
        self.backend: str = solution.backend
        self.durations: List[float] = list(solution.durations())
        self.parameters: Dict[str, float] = dict(s.get("parameters", {}))

    @property
    def converged(self) -> bool:
        """status is success or acceptable."""
        return self.status in ("success", "acceptable")

    def phase(self, name: str) -> PhaseResult:
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(f"no phase '{name}' (phases: {', '.join(p.name for p in self.phases)})")

    def summary(self) -> Dict[str, Any]:
        """summary.json's contents as a dict."""
        return json.loads(json.dumps(self._summary))

    def report(self) -> str:
        """The report ``galileo solve`` prints."""
        return self._solution.report()

    def mesh_history(self) -> Optional[Dict[str, Any]]:
        """mesh_history.json as a dict {reached, message, passes}, for a problem with
        mesh_refinement (else None)."""
        text = self._solution.mesh_history()
        return json.loads(text) if text else None

    def table(self, dense: bool = False) -> Dict[str, np.ndarray]:
        """All phases' columns, as trajectory.csv (or trajectory_dense.csv) has them: "phase"
        (index), "t", then every state and control name, NaN where a phase lacks one."""
        phases = self.dense if dense else self.phases
        names: List[str] = []
        for p in phases:
            for n in p.state_names + p.control_names:
                if n not in names:
                    names.append(n)
        n_rows = sum(len(p.time) for p in phases)
        cols: Dict[str, np.ndarray] = {"phase": np.concatenate(
            [np.full(len(p.time), k, dtype=np.int64) for k, p in enumerate(phases)])
            if phases else np.zeros(0, dtype=np.int64)}
        cols["t"] = np.concatenate([p.time for p in phases]) if phases else np.zeros(0)
        for n in names:
            cols[n] = np.full(n_rows, np.nan)
        row = 0
        for p in phases:
            for n, v in p.table().items():
                if n != "t":
                    cols[n][row:row + len(p.time)] = v
            row += len(p.time)
        return cols

    def write(self, out: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the folder ``galileo solve --out`` writes (summary.json, trajectory.csv, ...),
        whole or not at all; ``galileo plot`` draws it."""
        self._solution.write(os.fspath(out))

    def __repr__(self) -> str:
        return (f"<galileo.Result {self.status}: objective {self.objective:.10g}, "
                f"{self.iterations} iterations, {self.wall_time_s:.3g} s, backend {self.backend}>")


def _number(v: Any) -> float:
    return float("nan") if v is None else float(v)
