"""galileo.mpc: scenarios run as `galileo mpc` runs them, and the MPC stepped from Python."""
import csv
import json
import os

import numpy as np
import pytest

import galileo
from conftest import EXAMPLES, cli
from galileo.problem import to_yaml_text

SCENARIOS = os.path.join(EXAMPLES, "scenarios")
# Columns of log.csv that are wall-clock times, which differ from run to run.
TIMINGS = {"mpc_ms", "wbc_us"}


def scenario_file(tmp_path, name, **changes):
    """A copy of examples/scenarios/NAME.yaml with `changes` (key path: value), its model path
    absolute, and without the compute delay: a run that does not depend on the wall clock."""
    source = galileo._core.Source()
    source.path = os.path.join(SCENARIOS, name + ".yaml")
    tree = galileo._core.read_tree(source)
    tree["robot"]["model"] = os.path.normpath(os.path.join(SCENARIOS, tree["robot"]["model"]))
    tree["mpc"]["compute_delay"] = False
    for key, value in changes.items():
        node = tree
        *path, last = key.split(".")
        for k in path:
            node = node.setdefault(k, {})
        node[last] = value
    path = tmp_path / (name + ".yaml")
    path.write_text(to_yaml_text(tree))
    return str(path)


def read_log(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_a_run_is_the_command_lines(tmp_path):
    path = scenario_file(tmp_path, "go1_trot_forward", duration=0.6)
    p = cli("mpc", path, "--quiet", "--out", str(tmp_path / "cli"))
    assert p.returncode == 0, p.stderr
    run = galileo.mpc.run(path)
    assert run.status == "completed" and run.exit_code == 0 and not run.fell
    with open(tmp_path / "cli" / "summary.json") as f:
        summary = json.load(f)
    for key in ("status", "fell", "simulated_s", "distance_m", "mpc_updates", "mpc_failures",
                "mpc_iterations", "min_base_height_m", "max_tilt_rad", "final_yaw_rad"):
        assert run.summary[key] == summary[key], key
    header, rows = read_log(tmp_path / "cli" / "log.csv")
    assert run.columns == header
    assert len(run.time) == len(rows) == 60  # a row every 10 ms
    for j, name in enumerate(header):
        if name in TIMINGS:
            continue
        if name in ("stance", "contact"):
            assert list(run.log[name]) == [r[j] for r in rows], name
        else:
            np.testing.assert_array_equal(run.log[name], [float(r[j]) for r in rows], err_msg=name)
    assert run.log["base_z"].dtype == np.float64
    run.write(tmp_path / "py")
    assert sorted(os.listdir(tmp_path / "py")) == ["log.csv", "summary.json"]
    assert (tmp_path / "py" / "log.csv").read_text().splitlines()[0] == ",".join(header)


def test_duration_backend_and_a_dict_scenario(tmp_path):
    source = galileo._core.Source()
    source.path = os.path.join(SCENARIOS, "go1_stand.yaml")
    tree = galileo._core.read_tree(source)
    run = galileo.mpc.run(tree, duration=0.2, backend="ipopt", base_dir=SCENARIOS,
                          overrides={"mpc.real_time_iteration": False})
    assert run.status == "completed" and run.summary["backend"] == "ipopt"
    assert run.simulated_s == pytest.approx(0.2) and run.summary["mpc_failures"] == 0
    assert run.log["base_z"].min() > 0.25  # it stands


def test_bad_scenarios_are_the_command_lines_errors(tmp_path):
    path = scenario_file(tmp_path, "go1_stand", mpc={"horizon_phases": 2, "segmnts": 2})
    p = cli("mpc", path, "--quiet", "--out", str(tmp_path / "cli"), check=False)
    assert p.returncode == 2
    expected = p.stderr.strip()[len("galileo: error: "):]
    assert "did you mean 'segments'" in expected
    with pytest.raises(galileo.Error) as e:
        galileo.mpc.run(path)
    assert str(e.value) == expected
    with pytest.raises(galileo.Error, match="--duration must be a positive number"):
        galileo.mpc.run(scenario_file(tmp_path, "go1_stand"), duration=-1)
    with pytest.raises(galileo.Error, match="unknown backend 'ipop'"):
        galileo.mpc.run(scenario_file(tmp_path, "go1_stand", **{"mpc.backend": "ipop"}))
    assert not (tmp_path / "cli").exists()


def test_ctrl_c_during_a_run_is_status_interrupted(tmp_path):
    def stop(line):
        raise KeyboardInterrupt

    run = galileo.mpc.run(scenario_file(tmp_path, "go1_stand"), duration=2.0, on_status=stop)
    assert run.status == "interrupted" and run.exit_code == 130
    assert 0 < run.simulated_s < 0.5


def test_the_first_plan_from_python_is_galileo_mpcs(tmp_path):
    path = scenario_file(tmp_path, "go1_trot_forward", duration=0.01)
    p = cli("mpc", path, "--quiet", "--out", str(tmp_path / "cli"))
    assert p.returncode == 0, p.stderr
    header, rows = read_log(tmp_path / "cli" / "log.csv")
    logged = dict(zip(header, rows[0]))  # the step from t = 0, on the first plan
    mpc = galileo.mpc.Mpc(path)
    # The command at t = 0: the scenario's first command ramps in from rest.
    plan = mpc.update(0.0, mpc.initial_state(), forward=float(logged["cmd_forward"]),
                      lateral=float(logged["cmd_lateral"]),
                      yaw_rate=float(logged["cmd_yaw_rate"]),
                      heading=float(logged["cmd_heading"]))
    update = plan.summary
    assert update["used"] and update["status"] in ("success", "acceptable", "max_iterations")
    assert plan.valid and plan.t0 == 0.0 and plan.phases[0].time[0] == 0.0
    x, u, stance = mpc.sample(0.0)
    assert "".join("1" if s else "0" for s in stance) == logged["stance"]
    for f, foot in enumerate(["FR_foot", "FL_foot", "RR_foot", "RL_foot"]):
        for k, axis in enumerate("xyz"):
            # log.csv has 6 significant digits
            assert u[3 * f + k] == pytest.approx(float(logged[f"plan_{foot}_f{axis}"]),
                                                 rel=1e-5, abs=1e-6), (foot, axis)


def test_a_loop_closed_in_python_follows_its_command():
    mpc = galileo.mpc.Mpc(os.path.join(SCENARIOS, "go1_trot_forward.yaml"),
                          overrides={"mpc.real_time_iteration": False})
    x = mpc.initial_state()
    names = None
    start = None
    failures = 0
    for k in range(50):  # 1 s at 50 Hz; the "simulator" follows the plan exactly
        t = 0.02 * k
        update = mpc.update(t, x, forward=0.3).summary
        failures += not update["used"] and not update["skipped"]
        names = names or mpc.state_names
        if start is None:
            start = x[names.index("px") if "px" in names else names.index("cx")]
        x, u, stance = mpc.sample(t + 0.02)
        assert x.shape == (len(names),) and u.shape == (len(mpc.control_names),)
    plan = mpc.plan
    assert plan.valid and plan.stance.shape == (len(plan.phases), mpc.num_contacts)
    assert plan.phase_start.shape == (len(plan.phases) + 1,)
    # A trot: diagonal pairs in stance, FR with RL and FL with RR.
    for row in plan.stance:
        assert row[0] == row[3] and row[1] == row[2]
    end = x[names.index("px") if "px" in names else names.index("cx")]
    assert failures == 0
    assert 0.2 < end - start < 0.4, end - start  # 0.3 m/s for 1 s, within a stride
    with pytest.raises(galileo.Error, match="entries"):
        mpc.update(1.0, x[:-1])


def test_the_planner_state_from_mujocos_state(tmp_path):
    mpc = galileo.mpc.Mpc(scenario_file(tmp_path, "go1_stand"))
    with pytest.raises(galileo.Error, match="19 positions and 18 velocities, got 3 and 3"):
        mpc.planner_state([0.0] * 3, [0.0] * 3)
    with pytest.raises(galileo.Error, match="not finite"):
        mpc.planner_state([float("nan")] * 19, [0.0] * 18)
    # The home pose raised 0.1 m and moving forward at 1 m/s (the whole body translating):
    # the CoM and the feet 0.1 m higher, the momentum m v with the model's mass, which
    # galileo check-robot reads independently.
    home = mpc.initial_state()
    assert mpc.update(0.0, home).summary["used"]
    names = mpc.state_names
    qpos = [0.0, 0.0, 0.2878 + 0.1, 1.0, 0.0, 0.0, 0.0] + [0.0, 0.9, -1.8] * 4
    qvel = [1.0] + [0.0] * 17
    x = mpc.planner_state(qpos, qvel)
    for name in ("pz", "FR_foot_z", "RL_foot_z"):
        assert x[names.index(name)] - home[names.index(name)] == pytest.approx(0.1, abs=1e-12)
    report = json.loads(cli("check-robot", os.path.join(EXAMPLES, "..", "models", "go1", "go1.xml"),
                            "--json").stdout)
    mass = float(next(c for c in report["checks"] if c["name"] == "masses and inertias")
                 ["detail"].split()[0])
    assert x[names.index("Lx")] == pytest.approx(mass, abs=1e-3)  # 1 m/s, kg to the report's 3 decimals
    assert x[names.index("Ly")] == pytest.approx(0.0, abs=1e-12)


def test_a_loop_stepped_from_python_is_galileo_mpcs(tmp_path):
    # The MPC updated by a Python controller at each tick, with what galileo mpc would give
    # it: the same run, row for row. Without the preparation ahead, which a controller
    # turns off, in both.
    path = scenario_file(tmp_path, "go1_trot_forward", duration=1.5,
                         **{"mpc.prepare_ahead": False})
    p = cli("mpc", path, "--quiet", "--out", str(tmp_path / "cli"))
    assert p.returncode == 0, p.stderr
    header, rows = read_log(tmp_path / "cli" / "log.csv")
    ticks = []

    def controller(mpc, t, x, command):
        ticks.append(t)
        mpc.update(t, x, **command)

    run = galileo.mpc.run(path, controller=controller)
    assert run.status == "completed" and len(ticks) > 100  # 200 Hz, but the phases' ends
    for j, name in enumerate(header):
        if name not in TIMINGS and name not in ("stance", "contact"):
            np.testing.assert_array_equal(run.log[name], [float(r[j]) for r in rows],
                                          err_msg=name)
    # A controller that commands otherwise changes the run: standing, not trotting forward.
    still = galileo.mpc.run(path, controller=lambda mpc, t, x, c: mpc.update(t, x, forward=0.0))
    assert run.summary["distance_m"] > 0.1  # it trots from 0.6 s
    assert abs(still.summary["distance_m"]) < 0.2 * run.summary["distance_m"]
    # The borrowed MPC is gone with its run; a controller's exception ends the run.
    kept = []
    galileo.mpc.run(path, duration=0.05, controller=lambda mpc, t, x, c: (
        kept.append(mpc), mpc.update(t, x, **c)))
    with pytest.raises(galileo.Error, match="run that has ended"):
        kept[0].sample(0.0)

    def fails(mpc, t, x, c):
        raise RuntimeError("from the controller")

    with pytest.raises(RuntimeError, match="from the controller"):
        galileo.mpc.run(path, controller=fails)


def test_the_real_time_iteration_stepped_from_python_is_galileo_mpcs(tmp_path):
    # galileo mpc's own loop (real-time iteration, each update prepared one period ahead,
    # no compute delay) written in Python with prepare and feedback: the same run.
    path = scenario_file(tmp_path, "go1_trot_forward", duration=1.0)
    p = cli("mpc", path, "--quiet", "--out", str(tmp_path / "cli"))
    assert p.returncode == 0, p.stderr
    header, rows = read_log(tmp_path / "cli" / "log.csv")
    period = 5 * 0.001  # 200 Hz on the model's 1 ms step
    prepared = []

    def controller(mpc, t, x, c):
        prepared.append(mpc.feedback(t, x, **c).summary["prepared"])
        t_next = t + 1.0 * period
        mpc.prepare(t_next, **dict(c, heading=c["heading"] + c["yaw_rate"] * (t_next - t)))

    run = galileo.mpc.run(path, controller=controller)
    assert run.status == "completed" and sum(prepared) > 0.8 * len(prepared)
    for j, name in enumerate(header):
        if name not in TIMINGS and name not in ("stance", "contact"):
            np.testing.assert_array_equal(run.log[name], [float(r[j]) for r in rows],
                                          err_msg=name)
    mpc = galileo.mpc.Mpc(path)
    assert not mpc.prepare(0.0) and mpc.why_not  # no plan yet to predict from
