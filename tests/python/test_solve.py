"""galileo.solve against `galileo solve` on the same files, and the Result's layout."""
import csv
import os

import numpy as np
import pytest

import galileo
from conftest import cli_solve, example, problem_files


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


@pytest.mark.parametrize("path", problem_files(), ids=os.path.basename)
def test_every_example_matches_the_command_line(path, tmp_path):
    summary = cli_solve(path, tmp_path / "cli")
    r = galileo.solve(path)
    assert r.status == summary["status"]
    assert r.iterations == summary["iterations"]
    a, b = r.objective, summary["objective"]
    assert abs(a - b) <= 1e-12 * max(1.0, abs(b)), (a, b)
    # The points themselves, against trajectory.csv (%.17g: exact round trips).
    header, rows = read_csv(tmp_path / "cli" / "trajectory.csv")
    table = r.table()
    assert list(table) == header
    for j, name in enumerate(header):
        column = np.array([float(row[j]) if row[j] else np.nan for row in rows])
        np.testing.assert_array_equal(table[name], column, err_msg=name)


def test_result_arrays_have_the_documented_shapes(brachistochrone):
    r = galileo.solve(brachistochrone)
    assert r.converged and r.status == "success"
    assert len(r.phases) == 1 and len(r.dense) == 1
    p = r.phases[0]
    n = len(p.time)
    assert n == 4 * 8 + 1  # the phase start and 4 segments x 8 collocation points
    assert p.states.shape == (n, 3) and p.controls.shape == (n, 1)
    assert p.time.dtype == p.states.dtype == p.controls.dtype == np.float64
    assert p.state_names == ["x", "y", "v"] and p.control_names == ["theta"]
    assert np.all(np.isfinite(p.states)) and np.all(np.isfinite(p.controls))
    assert p.time[0] == 0.0 and p.time[-1] == pytest.approx(r.durations[0], abs=1e-14)
    np.testing.assert_array_equal(p.state("y"), p.states[:, 1])
    with pytest.raises(KeyError, match="has no state 'z'"):
        p.state("z")
    # Costates at the collocation points (Ipopt gives multipliers): one per state.
    assert p.costates.shape == (n - 1, 3) and p.hamiltonian.shape == (n - 1,)
    # The minimum-time Hamiltonian is constant at -1 (H + dPhi/dt = 0, Phi = tf).
    np.testing.assert_allclose(p.hamiltonian, -1.0, atol=1e-6)
    d = r.dense[0]
    assert d.states.shape[1] == 3 and len(d.time) > n
    s = r.summary()
    assert s["objective"] == r.objective and s["phases"][0]["name"] == "descent"
    assert r.durations[0] == pytest.approx(0.824759143157, abs=1e-9)  # the cycloid's tf*


def test_options_overrides_and_backend(brachistochrone):
    r = galileo.solve(brachistochrone, backend="nlopt", options={"max_iterations": 500},
                      overrides={"phases[0].segments": 6})
    assert r.backend == "nlopt"
    assert len(r.phases[0].time) == 6 * 8 + 1
    assert r.summary()["overrides"] == ["phases[0].segments=6", "solver.max_iterations=500"]
    assert r.durations[0] == pytest.approx(0.824759143157, abs=1e-6)


def test_a_warm_start_from_a_result_equals_one_from_its_folder(brachistochrone, tmp_path):
    coarse = galileo.solve(brachistochrone)
    coarse.write(tmp_path / "coarse")
    fine = {"phases[0].segments": 12}
    from_result = galileo.solve(brachistochrone, guess=coarse, overrides=fine)
    from_folder = galileo.solve(brachistochrone, guess=tmp_path / "coarse", overrides=fine)
    cold = galileo.solve(brachistochrone, overrides=fine)
    assert from_result.iterations == from_folder.iterations < cold.iterations
    assert from_result.objective == pytest.approx(from_folder.objective, abs=1e-12)


def test_a_guess_from_another_problem_is_refused(brachistochrone):
    other = galileo.solve(example("bryson_denham.yaml"))
    with pytest.raises(galileo.Error) as e:
        galileo.solve(brachistochrone, guess=other)
    assert str(e.value) == ("guess: the earlier run's phase 0 ('descent') has the states "
                            "(x1, x2, cost), this problem's (x, y, v)")


def test_write_makes_the_command_lines_folder(brachistochrone, tmp_path):
    cli_solve(brachistochrone, tmp_path / "cli")
    galileo.solve(brachistochrone).write(tmp_path / "py")
    assert sorted(os.listdir(tmp_path / "py")) == sorted(os.listdir(tmp_path / "cli"))
    for f in ("trajectory.csv", "trajectory_dense.csv", "costates.csv", "bounds.csv"):
        assert (tmp_path / "py" / f).read_text() == (tmp_path / "cli" / f).read_text(), f


def test_static_parameters_and_mesh_history():
    r = galileo.solve(example("expressions/spring_stiffness.yaml"))
    assert r.converged and len(r.parameters) == 1
    name, value = next(iter(r.parameters.items()))
    assert np.isfinite(value)
    r = galileo.solve(example("brachistochrone.yaml"),
                      overrides={"mesh_refinement": {"tolerance": 1e-8, "max_passes": 3}})
    history = r.mesh_history()
    assert history is not None and len(history["passes"]) >= 1
    assert history["passes"][-1]["objective"] == pytest.approx(r.objective, abs=1e-12)


def test_on_iteration_sees_each_iteration_and_can_stop(brachistochrone):
    seen = []
    r = galileo.solve(brachistochrone, on_iteration=lambda it: seen.append(it["iteration"]))
    assert r.converged and len(seen) >= r.iterations
    r = galileo.solve(brachistochrone, on_iteration=lambda it: it["iteration"] < 3)
    assert r.status == "interrupted" and r.iterations <= 4

    def fails(it):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        galileo.solve(brachistochrone, on_iteration=fails)
    # Its result is taken for its truth, as by `if`: 0 stops, a word goes on; one without a
    # truth raises its error.
    assert galileo.solve(brachistochrone, on_iteration=lambda it: 0).status == "interrupted"
    assert galileo.solve(brachistochrone, on_iteration=lambda it: "go").converged

    class NoTruth:
        def __bool__(self):
            raise ValueError("no truth")

    with pytest.raises(ValueError, match="no truth"):
        galileo.solve(brachistochrone, on_iteration=lambda it: NoTruth())


def test_solver_failures_are_statuses(brachistochrone):
    r = galileo.solve(brachistochrone, options={"max_iterations": 2})
    assert r.status == "max_iterations" and not r.converged and r.iterations == 2
    # Unreachable: x(tf) = 2 with the control held at 0 (straight down).
    r = galileo.solve(brachistochrone, overrides={
        "phases[0].control_bounds": {"lower": [0], "upper": [0]}})
    assert r.status == "infeasible" and not r.converged
