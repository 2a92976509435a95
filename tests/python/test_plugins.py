"""galileo.plugins and galileo.load_plugins against `galileo plugins --json`."""
import json
import os

import pytest

import galileo
from conftest import BUILD, cli


def test_plugins_are_the_command_lines():
    listed = json.loads(cli("plugins", "--json").stdout)["plugins"]
    assert galileo.plugins() == listed
    names = {(p["kind"], p["name"]) for p in listed}
    assert ("backend", "ipopt") in names and ("dynamics", "brachistochrone") in names


def test_load_plugins_adds_a_library_for_later_calls():
    pendulum = os.path.join(BUILD, "tests", "example_plugins", "pendulum.so")
    problem = galileo.Problem("swing")
    problem.add_phase("swing", dynamics={"type": "pendulum", "length": 0.5}, segments=16,
                      degree=8, duration=2.0, initial_state=[0, 0],
                      final_state=[3.141592653589793, 0],
                      running_cost={"type": "quadratic", "control_weights": [2]})
    before = {p["name"] for p in galileo.plugins()}
    if "pendulum" not in before:
        with pytest.raises(galileo.Error, match="pendulum"):
            problem.check()
    listed = galileo.load_plugins(pendulum)
    assert any(p["name"] == "pendulum" and p["path"].endswith("pendulum.so") for p in listed)
    r = galileo.solve(problem)
    assert r.status == "success" and r.objective > 0


def test_load_plugins_refuses_what_cannot_be_loaded(tmp_path):
    with pytest.raises(galileo.Error, match="no such file or folder"):
        galileo.load_plugins(tmp_path / "missing.so")
    wrong_abi = os.path.join(BUILD, "tests", "plugins", "test_wrong_abi.so")
    with pytest.raises(galileo.Error, match="plugin ABI version"):
        galileo.load_plugins(wrong_abi)
    assert all(not p["path"].endswith("test_wrong_abi.so") for p in galileo.plugins())


def test_a_nan_from_a_plugin_is_a_status():
    galileo.load_plugins(os.path.join(BUILD, "tests", "plugins", "test_nan_dynamics.so"))
    p = galileo.Problem("nan")
    p.add_phase("ramp", dynamics={"type": "nan_above", "threshold": 0.5}, segments=4, degree=3,
                duration=1.0, initial_state=[0], final_state=[1],
                running_cost={"type": "quadratic", "control_weights": [1]})
    r = galileo.solve(p)
    assert r.status == "evaluation_error" and not r.converged
    assert "phase 'ramp'" in r.message and "nan_above" in r.message
