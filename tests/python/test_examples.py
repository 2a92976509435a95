"""The example scripts of examples/python run and draw their figures."""
import os
import subprocess
import sys

import pytest

from conftest import EXAMPLES


@pytest.mark.parametrize("script,figure,expect", [
    ("brachistochrone.py", "brachistochrone.png", "tf = 0.82475914"),
    ("go1_trot.py", "go1_trot_base_height.png", "base height from 0.2"),
])
def test_example_script(script, figure, expect, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    p = subprocess.run([sys.executable, os.path.join(EXAMPLES, "python", script), str(tmp_path)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert expect in p.stdout, p.stdout
    png = tmp_path / figure
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000
