"""Galileo from Python: LGR pseudospectral trajectory optimization on manifolds.

    import galileo
    result = galileo.solve("brachistochrone.yaml")
    result.status, result.objective, result.phases[0].states

Problems are problem files (docs/problem-file.md), read from YAML or built as dicts
(galileo.Problem); they are loaded and solved exactly as ``galileo solve`` does it.
See docs/python.md.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Dict, List, Optional, Union

from . import _core
from . import mpc
from ._core import Error, __version__
from .problem import Problem, flow
from .result import PhaseResult, Result

__all__ = ["Error", "PhaseResult", "Problem", "Result", "__version__", "load_plugins", "mpc",
           "plugins", "refused_plugins", "solve"]

PathLike = Union[str, "os.PathLike[str]"]

# Plugin folders and libraries added by load_plugins, searched first by every later call.
_plugin_paths: List[str] = []


def solve(problem: Union[Problem, PathLike], backend: Optional[str] = None,
          options: Optional[Dict[str, Any]] = None, guess: Union[None, Result, PathLike] = None,
          *, derivatives: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None,
          on_iteration: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
          verbose: bool = False) -> Result:
    """Solves a problem (a Problem or the path of a problem file) as ``galileo solve`` does.

    backend: an NLP backend's name, instead of the file's (``--backend``).
    options: the file's ``solver`` keys to change, e.g. {"tolerance": 1e-10, "max_iterations": 50}.
    guess: an earlier Result, or the ``--out`` folder of an earlier run (``--guess``).
    derivatives: "auto", "taped" or "dense_forward" (``--derivatives``).
    overrides: {key path: value}, as ``--set KEY=VALUE`` ({"phases[0].segments": 40}).
    on_iteration: called with each iteration's {iteration, objective, primal_infeasibility,
        dual_infeasibility, barrier_parameter, step_size, elapsed_s}; returning False stops
        the solve (status "interrupted").
    verbose: let the backend print its own log.

    Solver failures are statuses (``result.status``); bad input raises galileo.Error with the
    command line's message. The solve releases the GIL; Ctrl-C stops it at its next iteration
    with status "interrupted".
    """
    if not isinstance(problem, Problem):
        problem = Problem.from_yaml(problem)
    if options is not None and not isinstance(options, dict):
        raise Error(f"options must be a dict of solver keys, not {type(options).__name__}")
    if overrides is not None and not isinstance(overrides, dict):
        raise Error(f"overrides must be a dict {{key path: value}}, not {type(overrides).__name__}")
    extra = [f"{k}={flow(v)}" for k, v in (overrides or {}).items()]
    extra += [f"solver.{k}={flow(v)}" for k, v in (options or {}).items()]
    guess_dir, guess_solution = "", None
    if isinstance(guess, Result):
        guess_solution = guess._solution
    elif guess is not None:
        guess_dir = os.fspath(guess)
    solution = _core.solve(problem.source(extra), backend or "", derivatives or "", guess_dir,
                           guess_solution, verbose, on_iteration, list(_plugin_paths))
    return Result(solution)


def load_plugins(paths: Union[PathLike, List[PathLike]]) -> List[Dict[str, str]]:
    """Adds plugin folders or library files, searched before GALILEO_PLUGIN_PATH and the
    installed plugins by every later call; a library that cannot be loaded raises Error.
    Returns plugins()."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    added = []
    for p in paths:
        path = os.path.abspath(os.fspath(p))
        if not os.path.exists(path):
            raise Error(f"load_plugins: no such file or folder: {path}")
        added.append(path)
    _core.check_plugin_paths(added + _plugin_paths)
    _plugin_paths[:0] = added
    return plugins()


def _listing() -> Dict[str, Any]:
    return json.loads(_core.plugins_json(list(_plugin_paths)))


def plugins() -> List[Dict[str, str]]:
    """Every plugin found, built-ins first, as ``galileo plugins --json`` lists them:
    [{name, kind, version, path, description}]."""
    return _listing()["plugins"]


def refused_plugins() -> List[Dict[str, str]]:
    """Libraries on the search path that were not loaded: [{path, reason}]."""
    return _listing()["refused"]
