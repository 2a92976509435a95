"""galileo.Problem: built in Python, read from YAML, written back; its errors as the CLI's."""
import os

import pytest

import galileo
from conftest import cli, cli_solve, example, problem_files


def brachistochrone_in_python():
    p = galileo.Problem("brachistochrone")
    p["solver"] = {"tolerance": 1e-12, "constraint_tolerance": 1e-12}
    p.add_phase("descent", dynamics={"type": "brachistochrone", "g": 9.8}, segments=4, degree=8,
                duration={"lower": 0.1, "upper": 5.0, "guess": 1.0}, initial_state=[0, 0, 0],
                final_state=[2, 2, None], control_bounds={"lower": [-3.2], "upper": [3.2]},
                guess={"state": [[0, 0, 0], [2, 2, 6]], "control": [[1.5], [0.5]]},
                terminal_cost={"type": "duration"})
    return p


def test_a_problem_built_in_python_solves_as_its_file(brachistochrone):
    built = galileo.solve(brachistochrone_in_python())
    from_file = galileo.solve(brachistochrone)
    assert built.status == "success"
    assert built.objective == from_file.objective
    assert built.iterations == from_file.iterations


def test_to_yaml_is_a_problem_file_the_command_line_solves(tmp_path):
    p = brachistochrone_in_python()
    path = tmp_path / "built.yaml"
    path.write_text(p.to_yaml())
    summary = cli_solve(str(path), tmp_path / "out")
    assert summary["objective"] == galileo.solve(p).objective
    # And it reads back into the same tree.
    assert galileo.Problem.from_yaml(path).data == p.data


def test_numpy_values_and_special_numbers_round_trip():
    import numpy as np
    p = galileo.Problem.from_dict({"name": "n", "phases": [{"name": "a", "dynamics": "d",
                                   "bounds": np.array([0.5, np.inf, -np.inf]), "flag": True,
                                   "note": "x[0]^2 + u: 1", "k": np.int64(3)}]})
    tree = galileo._core.read_tree(p.source())
    assert tree["phases"][0]["bounds"] == [0.5, float("inf"), float("-inf")]
    assert tree["phases"][0]["flag"] is True and tree["phases"][0]["k"] == 3
    assert tree["phases"][0]["note"] == "x[0]^2 + u: 1"


def test_set_overrides_a_file_as_the_command_lines_set(brachistochrone, tmp_path):
    p = galileo.Problem.from_yaml(brachistochrone).set("phases[0].segments", 6)
    assert p.overrides == ["phases[0].segments=6"]
    assert "segments: 6" in p.to_yaml()
    summary = cli_solve(brachistochrone, tmp_path / "cli", "--set", "phases[0].segments=6")
    r = p.solve()
    assert r.objective == summary["objective"] and r.iterations == summary["iterations"]
    # Unedited and without overrides, to_yaml is the file itself, comments and all.
    assert galileo.Problem.from_yaml(brachistochrone).to_yaml() == open(brachistochrone).read()


def test_check_describes_without_solving(brachistochrone):
    d = galileo.Problem.from_yaml(brachistochrone).check()
    assert d["name"] == "brachistochrone" and d["backend"] == "ipopt"
    assert d["phases"] == [{"name": "descent", "state_names": ["x", "y", "v"],
                            "control_names": ["theta"]}]


def cli_error(*args):
    p = cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    prefix = "galileo: error: "
    assert p.stderr.startswith(prefix), p.stderr
    return p.stderr[len(prefix):].strip()


def test_errors_carry_the_command_lines_message_and_place(brachistochrone, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(brachistochrone).read().replace("segments: 4", "segmnts: 4"))
    expected = cli_error("solve", str(bad))
    assert "bad.yaml:" in expected and "did you mean 'segments'" in expected
    with pytest.raises(galileo.Error) as e:
        galileo.solve(str(bad))
    assert str(e.value) == expected
    # A bad override, as --set gives it.
    expected = cli_error("solve", brachistochrone, "--set", "phases[0].degree=hello")
    with pytest.raises(galileo.Error) as e:
        galileo.solve(brachistochrone, overrides={"phases[0].degree": "hello"})
    assert str(e.value) == expected
    # A missing file and a YAML syntax error, at Problem.from_yaml already.
    expected = cli_error("solve", str(tmp_path / "none.yaml"))
    with pytest.raises(galileo.Error) as e:
        galileo.Problem.from_yaml(tmp_path / "none.yaml")
    assert str(e.value) == expected
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: [unclosed\n")
    expected = cli_error("solve", str(broken))
    with pytest.raises(galileo.Error) as e:
        galileo.Problem.from_yaml(broken)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)


def test_errors_of_a_built_problem_point_into_its_yaml(tmp_path):
    p = brachistochrone_in_python()
    p.phases[0]["degre"] = 8
    with pytest.raises(galileo.Error) as e:
        p.check()
    message = str(e.value)
    assert "did you mean 'degree'" in message
    line = int(message.split("(Problem.to_yaml())>:")[1].split(":")[0])
    assert p.to_yaml().splitlines()[line - 1].strip().startswith("degre:")
    # The same text given to the command line is refused at the same line.
    path = tmp_path / "built.yaml"
    path.write_text(p.to_yaml())
    assert f"built.yaml:{line}:" in cli_error("solve", str(path))
    with pytest.raises(galileo.Error, match="missing required key 'dynamics'"):
        galileo.Problem.from_dict({"phases": [{"dynamcs": "brachistochrone"}]}).check()
    with pytest.raises(galileo.Error, match="cannot hold object values"):
        galileo.Problem.from_dict({"name": object()}).to_yaml()


def test_a_file_edited_in_python_keeps_its_folder_for_relative_paths(tmp_path):
    # go1_trot_in_place names its robot model relative to its own folder.
    p = galileo.Problem.from_yaml(example("go1_trot_in_place.yaml"))
    p["name"] = "edited"
    d = p.check()
    assert d["name"] == "edited" and len(d["phases"]) > 1


@pytest.mark.parametrize("path", problem_files(), ids=os.path.basename)
def test_every_example_as_a_dict_solves_as_its_file(path):
    # The file read into a dict and written back as YAML by Problem (its expressions, paths,
    # bounds and nulls): the same problem, so the same solve.
    data = galileo.Problem.from_yaml(path).data
    built = galileo.Problem.from_dict(data, base_dir=os.path.dirname(path))
    assert built.source().text  # loaded from to_yaml()'s text, not the file
    a, b = galileo.solve(built), galileo.solve(path)
    assert a.status == b.status and a.iterations == b.iterations
    assert a.objective == b.objective or abs(a.objective - b.objective) <= 1e-12 * abs(b.objective)


def test_a_problem_built_with_a_schedule_has_no_phases_key():
    tree = galileo.Problem.from_yaml(example("go1_trot_in_place.yaml")).data
    p = galileo.Problem("trot", base_dir=os.path.dirname(example("go1_trot_in_place.yaml")))
    p["schedule"] = tree["schedule"]
    assert "phases" not in p and p.phases == []
    assert len(p.check()["phases"]) == len(galileo.Problem.from_yaml(
        example("go1_trot_in_place.yaml")).check()["phases"]) > 1
