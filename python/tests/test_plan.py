"""plan() and Planner (ask/tell) against `trajswarm plan`, bit for bit; callback and Ctrl-C."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import trajswarm
from conftest import run_cli

# what differs between two equal runs: the clock, and the files a CLI run lists
VOLATILE = {"timing", "files"}


def comparable(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k not in VOLATILE}


@pytest.fixture(scope="module")
def paper() -> trajswarm.Scenario:
    return trajswarm.Scenario.paper()


@pytest.fixture(scope="module")
def cli_dir(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli-plan")
    run_cli(cli, "plan", "--seed", "1", "--backend", "cpu", "--no-plots", "--out", str(out))
    return out


@pytest.fixture(scope="module")
def cli_front(cli_dir) -> dict:
    return json.loads((cli_dir / "front.json").read_text())


@pytest.fixture(scope="module")
def front(paper) -> trajswarm.Front:
    return trajswarm.plan(paper, seed=1, backend="cpu")


def test_plan_equals_cli_plan_bit_for_bit(front, cli_front):
    mine = json.loads(front.to_json())
    assert comparable(mine) == comparable(cli_front)
    # and the arrays are the file's numbers
    entries = cli_front["front"]
    assert len(front) == len(entries) == 100
    assert np.array_equal(front.dt, np.array([e["dt"] for e in entries]))
    assert np.array_equal(front.times, np.array([e["times"] for e in entries]))
    assert np.array_equal(front.F, np.array([e["objectives"] for e in entries]))
    cats = ["angle", "velocity", "acceleration", "jerk", "torque"]
    ratios = np.array([sum((e["ratios"][c] for c in cats), []) for e in entries])
    assert np.array_equal(front.ratios, ratios)
    assert np.array_equal(front.feasible, np.array([e["feasible"] for e in entries]))
    assert front.hypervolume == cli_front["hypervolume"]
    assert front.evaluations == cli_front["evaluations"] <= 40000
    assert not front.interrupted
    assert front.dt.shape == (100, 5) and front.times.shape == (100, 6)
    assert front.F.shape == (100, 3) and front.ratios.shape == (100, 30)


@pytest.mark.parametrize("kwargs,flags", [
    ({"seed": 4, "budget": 6000, "archive": 30},
     ["--seed", "4", "--budget", "6000", "--archive", "30"]),
    ({"seed": 2, "paper": True, "population": 40, "iterations": 10},
     ["--seed", "2", "--paper", "--population", "40", "--iterations", "10"]),
    ({"seed": 5, "algorithm": "traditional", "budget": 3000, "population": 50, "archive": 25},
     ["--seed", "5", "--algorithm", "traditional", "--budget", "3000", "--population", "50",
      "--archive", "25"]),
], ids=["budget-archive", "paper", "traditional"])
def test_overrides_equal_the_cli_options(cli, paper, tmp_path, kwargs, flags):
    run_cli(cli, "plan", *flags, "--backend", "cpu", "--no-plots", "--out", str(tmp_path))
    theirs = json.loads((tmp_path / "front.json").read_text())
    mine = json.loads(trajswarm.plan(paper, backend="cpu", **kwargs).to_json())
    assert comparable(mine) == comparable(theirs)


def test_save_writes_the_cli_files_byte_for_byte(front, cli_dir, tmp_path):
    out = tmp_path / "run"
    paths = front.save(out)
    names = sorted(p.rsplit("/", 1)[-1] for p in paths)
    data = ["archive.csv", "archive.json", "front.csv", "front.json", "history.csv"]
    assert names == data
    assert sorted(p.name for p in out.iterdir()) == data
    for name in ["archive.csv", "archive.json", "front.csv", "history.csv"]:
        assert (out / name).read_bytes() == (cli_dir / name).read_bytes(), name
    mine = json.loads((out / "front.json").read_text())
    theirs = json.loads((cli_dir / "front.json").read_text())
    assert mine["files"] == theirs["files"]
    assert comparable(mine) == comparable(theirs)
    # what it wrote reads back as the same front
    back = trajswarm.Front.load(out / "front.json")
    assert np.array_equal(back.F, front.F) and np.array_equal(back.dt, front.dt)
    # a loaded front has no archive or history to write
    with pytest.raises(ValueError, match="Front.load"):
        back.save(tmp_path / "again")


def test_ask_tell_with_problem_evaluate_equals_plan(paper, front):
    problem = trajswarm.Problem(paper, backend="cpu")
    planner = trajswarm.Planner(paper, seed=1)
    assert planner.n_var == 5 and planner.n_ieq_constr == problem.n_ieq_constr
    batches = 0
    while not planner.done:
        x = planner.ask()
        assert x is not None and x.shape[1] == 5
        planner.tell(*problem.evaluate(x))
        batches += 1
    assert planner.ask() is None
    asked = planner.result()
    assert batches > 50
    assert np.array_equal(asked.dt, front.dt)
    assert np.array_equal(asked.F, front.F)
    assert np.array_equal(asked.ratios, front.ratios)
    assert asked.hypervolume == front.hypervolume
    assert asked.evaluations == front.evaluations
    assert not asked.interrupted


def test_ask_tell_misuse_is_refused(paper):
    planner = trajswarm.Planner(paper, seed=2, budget=2000, archive=20, population=40)
    with pytest.raises(ValueError, match="no batch is out"):
        planner.tell(np.zeros((40, 3)), np.zeros((40, 30)))
    x = planner.ask()
    with pytest.raises(ValueError, match="tell its evaluations first"):
        planner.ask()
    with pytest.raises(ValueError, match="rows"):
        planner.tell(np.zeros((3, 3)), np.zeros((3, 30)))
    with pytest.raises(ValueError, match=r"shape \(n, 30\)"):
        planner.tell(np.zeros((40, 3)), np.zeros((40, 29)))
    with pytest.raises(ValueError, match="NaN"):
        planner.tell(np.full((40, 3), np.nan), np.zeros((40, 30)))
    problem = trajswarm.Problem(paper, backend="cpu")
    planner.tell(*problem.evaluate(x))
    early = planner.result()  # before the end: the front so far
    assert early.interrupted and early.evaluations == 40
    with pytest.raises(ValueError, match="already"):
        planner.ask()


def test_callback_sees_every_generation_and_can_stop(paper):
    seen = []

    def callback(state):
        seen.append(state)
        return len(seen) < 5

    front = trajswarm.plan(paper, seed=3, budget=4000, population=40, archive=20,
                           backend="cpu", callback=callback)
    assert len(seen) == 5
    assert [s["generation"] for s in seen] == list(range(5))
    assert all(s["evaluations"] == 40 * (k + 1) for k, s in enumerate(seen))
    assert all(s["archive_size"] > 0 for s in seen)
    assert front.interrupted and front.evaluations == 200
    # None (no return) goes on to the end
    count = []
    full = trajswarm.plan(paper, seed=3, budget=4000, population=40, archive=20,
                          backend="cpu", callback=lambda s: count.append(s) and None)
    assert not full.interrupted and len(count) > 5


def test_callback_exception_carries_the_front(paper):
    def boom(state):
        if state["generation"] == 2:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here") as info:
        trajswarm.plan(paper, seed=3, budget=4000, population=40, archive=20,
                       backend="cpu", callback=boom)
    front = info.value.front
    assert front.interrupted and front.evaluations == 120 and len(front) > 0


def test_ctrl_c_during_plan_raises_keyboard_interrupt_with_the_front(tmp_path):
    # Python's own SIGINT handler, as an interactive interpreter has it (a child of a shell's
    # background job inherits SIGINT ignored, and Python then installs none)
    code = """
import signal, sys, trajswarm
signal.signal(signal.SIGINT, signal.default_int_handler)
print("ready", flush=True)
try:
    trajswarm.plan(trajswarm.Scenario.paper(), budget=10_000_000, backend="cpu")
except KeyboardInterrupt as e:
    f = e.front
    print("interrupted", f.interrupted, f.evaluations, len(f), flush=True)
    sys.exit(3)
print("finished", flush=True)
"""
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.5)  # into the swarm
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    took = time.monotonic() - sent
    assert proc.returncode == 3, (out, err)
    words = out.split()
    assert words[0] == "interrupted" and words[1] == "True", out
    assert int(words[2]) > 0 and int(words[3]) > 0
    print(f"exited {took:.2f} s after SIGINT")
    assert took < 2.0, f"exited {took:.2f} s after SIGINT"


def test_ctrl_c_during_a_long_evaluate(tmp_path):
    code = """
import signal, sys, numpy as np, trajswarm
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in the test above
s = trajswarm.Scenario.paper()
p = trajswarm.Problem(s, backend="cpu")
x = np.tile(s.xu, (3_000_000, 1))
print("ready", flush=True)
try:
    p.evaluate(x)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
print("finished", flush=True)
"""
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 3, (out, err)
    assert time.monotonic() - sent < 2.0
