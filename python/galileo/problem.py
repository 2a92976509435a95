"""galileo.Problem: a problem file, read from YAML or built in Python (docs/python.md)."""

from __future__ import annotations

import copy
import json
import math
import os
import re
from typing import Any, Dict, List, Optional, Union

from . import _core

PathLike = Union[str, "os.PathLike[str]"]

# Scalars YAML reads back as the same text: words, names, paths (not null/true/false, which
# _scalar writes itself, nor text that would read as a number).
_PLAIN = re.compile(r"[A-Za-z_/][A-Za-z0-9_./-]*")
_KEYWORDS = {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "yes",
             "no", "on", "off", "y", "n"}


def _plain_data(value: Any) -> Any:
    """NumPy arrays and scalars as lists and Python numbers (anything with tolist/item)."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return value.tolist()
    return value


def _scalar(value: Any) -> str:
    value = _plain_data(value)
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        if _PLAIN.fullmatch(text) and text not in _KEYWORDS:
            return text
        return json.dumps(text)  # a JSON string is a YAML double-quoted scalar
    raise _core.Error(f"a problem cannot hold {type(value).__name__} values ({value!r})")


def flow(value: Any) -> str:
    """One value as YAML on one line: 1.5, [0, 1], {type: ipopt}."""
    value = _plain_data(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_scalar(str(k))}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    return _scalar(value)


def _is_flat(value: Any) -> bool:
    """Lists of scalars (and of such lists): written in flow style, as a person would."""
    value = _plain_data(value)
    if isinstance(value, dict):
        return False
    if isinstance(value, (list, tuple)):
        return all(_is_flat(v) for v in value)
    return True


def _inline(value: Any) -> bool:
    """What to_yaml_text writes on one line: lists of scalars, empty collections and short
    maps of scalars ({type: brachistochrone, g: 9.8})."""
    value = _plain_data(value)
    if isinstance(value, dict):
        return (all(not isinstance(_plain_data(v), (dict, list, tuple)) for v in value.values())
                and len(flow(value)) <= 60)
    return _is_flat(value) or value == []


def to_yaml_text(data: Dict[str, Any]) -> str:
    """The tree as block YAML, keys in their order."""
    lines: List[str] = []

    def emit(value: Any, indent: int) -> None:
        pad = " " * indent
        value = _plain_data(value)
        if isinstance(value, dict):
            for k, v in value.items():
                v = _plain_data(v)
                key = _scalar(str(k))
                if _inline(v):
                    lines.append(f"{pad}{key}: {flow(v)}")
                else:
                    lines.append(f"{pad}{key}:")
                    emit(v, indent + 2)
        else:  # a list holding maps or such lists
            for v in value:
                v = _plain_data(v)
                if _inline(v):
                    lines.append(f"{pad}- {flow(v)}")
                    continue
                start = len(lines)
                emit(v, indent + 2)
                lines[start] = pad + "- " + lines[start][indent + 2:]

    emit(data, 0)
    return "\n".join(lines) + "\n"


class Problem:
    """A multi-phase optimal-control problem, as a problem file (docs/problem-file.md) holds it.

    Made from a file (``Problem.from_yaml``), a dict of the file's keys (``Problem.from_dict``)
    or step by step (``Problem("name")``, ``add_phase``, ``problem["solver"] = {...}``).
    ``set(key, value)`` overrides one key as ``galileo solve --set`` does. Nothing is checked
    until ``check()`` or ``solve()``, which load it as ``galileo solve`` loads a file: an error
    is raised as ``galileo.Error`` with the command line's message and place (the file's line
    and column; for a problem built in Python, the line in ``to_yaml()``).
    """

    def __init__(self, name: str = "problem", *, backend: Optional[str] = None,
                 base_dir: Optional[PathLike] = None) -> None:
        # No `phases` key until add_phase: a problem may have a schedule write them instead.
        self._data: Optional[Dict[str, Any]] = {"name": name}
        if backend is not None:
            self._data["backend"] = backend
        self._path: Optional[str] = None
        self._as_read: Optional[Dict[str, Any]] = None
        self._overrides: List[str] = []
        self.base_dir = os.fspath(base_dir) if base_dir is not None else os.getcwd()

    @classmethod
    def from_yaml(cls, path: PathLike) -> "Problem":
        """The problem file at `path` (relative paths in it are relative to its folder)."""
        p = cls()
        p._path = os.fspath(path)
        p._data = None  # read on first use of data
        p.base_dir = os.path.dirname(os.path.abspath(p._path))
        source = _core.Source()
        source.path = p._path
        _core.read_tree(source)  # a missing file or a YAML syntax error is raised here
        return p

    @classmethod
    def from_dict(cls, data: Dict[str, Any], base_dir: Optional[PathLike] = None) -> "Problem":
        """A problem from a dict of the problem file's keys (copied)."""
        if not isinstance(data, dict):
            raise _core.Error(f"Problem.from_dict needs a dict, not {type(data).__name__}")
        p = cls(base_dir=base_dir)
        p._data = copy.deepcopy(data)
        return p

    @property
    def path(self) -> Optional[str]:
        """The file it was read from, if it was."""
        return self._path

    @property
    def data(self) -> Dict[str, Any]:
        """The problem's keys as a dict (without the overrides); editing it edits the problem."""
        if self._data is None:
            source = _core.Source()
            source.path = self._path
            self._data = _core.read_tree(source)
            self._as_read = copy.deepcopy(self._data)
        return self._data

    @property
    def overrides(self) -> List[str]:
        """The ``KEY=VALUE`` overrides given with ``set``, in order."""
        return list(self._overrides)

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.data[key] = value

    def __contains__(self, key: str) -> bool:
        return key in self.data

    @property
    def phases(self) -> List[Dict[str, Any]]:
        """The phases' dicts (empty for a problem whose schedule writes them)."""
        return self.data.get("phases", [])

    def add_phase(self, name: str, dynamics: Union[str, Dict[str, Any]], **keys: Any) -> Dict[str, Any]:
        """Appends a phase {name, dynamics, **keys} (the keys of a phase in a problem file:
        segments, degree, duration, initial_state, guess, running_cost, ...); returns it."""
        phase = {"name": name, "dynamics": dynamics, **keys}
        self.data.setdefault("phases", []).append(phase)
        return phase

    def set(self, key: str, value: Any) -> "Problem":
        """Overrides the key at a path (``phases[0].segments``, ``solver.tolerance``) as
        ``galileo solve --set KEY=VALUE`` does, when the problem is loaded; returns self."""
        self._overrides.append(f"{key}={flow(value)}")
        return self

    def _edited(self) -> bool:
        return self._path is None or (self._data is not None and self._data != self._as_read)

    def source(self, extra_overrides: Optional[List[str]] = None) -> "_core.Source":
        """What the loader reads: the file itself while unedited, else to_yaml()'s text."""
        s = _core.Source()
        if self._edited():
            s.text = to_yaml_text(self.data)
            # The name is where messages place the text, and its folder is where paths in it
            # are relative to (a robot model's, resolved by its plugin from the name): base_dir.
            name = str(self.data.get("name", "problem")).replace("/", "_")
            label = (f"{os.path.basename(self._path)} (edited in Python)" if self._path
                     else f"<problem '{name}' (Problem.to_yaml())>")
            folder = os.path.relpath(self.base_dir)
            s.name = label if folder == "." else os.path.join(folder, label)
            s.base_dir = self.base_dir
        else:
            s.path = self._path
        s.overrides = self._overrides + list(extra_overrides or [])
        return s

    def to_yaml(self) -> str:
        """The problem as a problem file (overrides applied), which ``galileo solve`` takes.
        An unedited file without overrides is its own text, comments and all."""
        if not self._edited() and not self._overrides:
            with open(self._path, encoding="utf-8") as f:
                return f.read()
        if not self._overrides:
            return to_yaml_text(self.data)
        return to_yaml_text(_core.read_tree(self.source()))

    def check(self, plugin_paths: Optional[List[str]] = None) -> Dict[str, Any]:
        """Loads the problem as a solve would (plugins made, every key checked) without
        solving: {name, backend, phases: [{name, state_names, control_names}], parameters}."""
        from . import _plugin_paths
        return _core.describe(self.source(), list(plugin_paths or []) + _plugin_paths)

    def solve(self, **kwargs: Any) -> "Any":
        """galileo.solve(self, **kwargs)."""
        from . import solve
        return solve(self, **kwargs)

    def __repr__(self) -> str:
        where = f" from {self._path}" if self._path else ""
        return f"<galileo.Problem '{self.data.get('name', '?')}'{where}, {len(self.phases)} phase(s)>"
