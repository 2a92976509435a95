"""Ctrl-C stops a solve with status interrupted; a solve lets other threads run, and solves
from several threads give what they give alone."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import galileo
from conftest import example

# A child that solves a long problem (a fine mesh to a tolerance it does not reach soon) and
# prints its status; "started" once the solver iterates, so the parent knows when to press.
# With "callback", each iteration sleeps in Python, where the signal mostly lands; without,
# the solve has no callback and the signal lands in C++.
CHILD = r"""
import sys, time, galileo
path, use_callback = sys.argv[1], sys.argv[2] == "callback"
state = {"started": False}
def started(it):
    if not state["started"]:
        print("started", flush=True)
        state["started"] = True
    time.sleep(0.01)
if not use_callback:
    print("started", flush=True)
never = 1e-300
r = galileo.solve(path, options={"max_iterations": 100000, "tolerance": never,
                                 "constraint_tolerance": never},
                  overrides={"phases[0].segments": 400, "backend_options": {
                      "acceptable_iter": 0, "acceptable_tol": never,
                      "acceptable_constr_viol_tol": never, "acceptable_dual_inf_tol": never,
                      "acceptable_compl_inf_tol": never}},
                  on_iteration=started if use_callback else None)
print("status", r.status, r.iterations, flush=True)
"""


def interrupt_child(script, args, wait):
    """Starts `python -c script args`, sends SIGINT `wait` seconds after it prints "started",
    and returns what it printed then, as words (it must exit 0)."""
    p = subprocess.Popen([sys.executable, "-c", script, *args], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(wait)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    assert p.returncode == 0, err
    return out.split()


def run_and_interrupt(mode):
    return interrupt_child(CHILD, [example("van_der_pol.yaml"), mode],
                           0.2 if mode == "callback" else 1.0)


def test_ctrl_c_during_the_solver_is_status_interrupted():
    words = run_and_interrupt("plain")
    assert words[:2] == ["status", "interrupted"], words


def test_ctrl_c_inside_the_callback_is_status_interrupted():
    words = run_and_interrupt("callback")
    assert words[:2] == ["status", "interrupted"], words


def test_a_solve_releases_the_interpreter():
    ticks = []
    done = threading.Event()
    result = {}

    def solve():
        result["r"] = galileo.solve(example("go1_trot_in_place.yaml"))
        done.set()

    t = threading.Thread(target=solve)
    start = time.monotonic()
    t.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    t.join()
    wall = time.monotonic() - start
    assert result["r"].converged
    # Held through the solve, the GIL would stop this loop for the whole solve; released,
    # the loop ticks throughout (its longest pause a small part of the solve).
    gaps = [b - a for a, b in zip([start] + ticks, ticks + [time.monotonic()])]
    assert len(ticks) > 20 and max(gaps) < 0.5 * wall, (len(ticks), max(gaps), wall)


def test_solves_in_threads_give_the_serial_results():
    # They take turns (MUMPS is not reentrant: run at once, four of these crashed the process).
    files = [example(f) for f in ("go1_trot_in_place.yaml", "brachistochrone.yaml",
                                  "van_der_pol.yaml", "go1_trot_forward_srb.yaml")]
    serial = [galileo.solve(f) for f in files]
    results = [None] * len(files)

    def solve(k):
        results[k] = galileo.solve(files[k])

    threads = [threading.Thread(target=solve, args=(k,)) for k in range(len(files))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(results, serial):
        assert (a.status, a.iterations, a.objective) == (b.status, b.iterations, b.objective)
        np.testing.assert_array_equal(a.table()["t"], b.table()["t"])


MPC_CHILD = r"""
import sys, galileo
said = []
def status(line):
    if not said:
        print("started", flush=True)
        said.append(True)
r = galileo.mpc.run(sys.argv[1], duration=60.0, on_status=status)
print("status", r.status, r.simulated_s, flush=True)
"""


def test_ctrl_c_during_an_mpc_run_is_status_interrupted():
    if not galileo._core.has_mpc:
        pytest.skip("this build has no MuJoCo, so no galileo.mpc")
    scenario = os.path.join(os.path.dirname(example("x")), "scenarios", "go1_stand.yaml")
    words = interrupt_child(MPC_CHILD, [scenario], 0.5)
    assert words[:2] == ["status", "interrupted"], words
    assert 0 < float(words[2]) < 60.0
