"""Shared fixtures of the Python package's tests. CTest runs them (tests/CMakeLists.txt,
galileo_pytest) with PYTHONPATH at the build tree's package and these variables set."""
import json
import os
import subprocess

import pytest

import galileo  # no fallback: a test that cannot import the package fails

BIN = os.environ["GALILEO_BIN"]
SOURCE = os.environ["GALILEO_SOURCE_DIR"]
BUILD = os.environ["GALILEO_BINARY_DIR"]
EXAMPLES = os.path.join(SOURCE, "examples")


def example(name):
    return os.path.join(EXAMPLES, name)


def problem_files():
    """Every bundled problem file: examples/*.yaml and examples/expressions/*.yaml."""
    files = []
    for folder in (EXAMPLES, os.path.join(EXAMPLES, "expressions")):
        files += sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".yaml"))
    return files


def cli(*args, check=True):
    """Runs the galileo command line; returns the completed process."""
    p = subprocess.run([BIN, *args], capture_output=True, text=True)
    if check and p.returncode not in (0, 1):
        raise AssertionError(f"galileo {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p


def cli_solve(path, out, *args):
    """`galileo solve -q PATH --out OUT ARGS`; returns summary.json as a dict."""
    cli("solve", "-q", path, "--out", str(out), *args)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


@pytest.fixture
def brachistochrone():
    return example("brachistochrone.yaml")
