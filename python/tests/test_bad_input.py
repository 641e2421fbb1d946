"""Every bad input raises a Python exception with the library's message, never a crash.

Each case runs in its own interpreter (`run_python`), so that a crash fails its test and not
the whole run.
"""

from __future__ import annotations

import pytest

from conftest import ROOT, run_python

PRELUDE = """
import numpy as np, trajswarm
s = trajswarm.Scenario.paper()
p = trajswarm.Problem(s, backend="cpu")
good = np.tile((s.xl + s.xu) / 2, (4, 1))
def check(call, kinds, text):
    try:
        call()
    except kinds as e:
        assert text in str(e), f"{text!r} not in {str(e)!r}"
        print("RAISED", type(e).__name__)
    else:
        print("NO ERROR")
"""

CASES = {
    # shape and column count
    "1-d row": ("lambda: p.evaluate(good[0])", "ValueError", "must have shape (n, 5), got (5,)"),
    "wrong columns": ("lambda: p.evaluate(np.ones((4, 4)))", "ValueError", "got (4, 4)"),
    "3-d": ("lambda: p.evaluate(np.ones((2, 4, 5)))", "ValueError", "got (2, 4, 5)"),
    "scalar": ("lambda: p.evaluate(1.0)", "ValueError", "got ()"),
    # values
    "nan": ("lambda: p.evaluate(np.where(np.arange(5) == 2, np.nan, good))",
            "ValueError", "X[0]: invalid dt[2]"),
    "inf": ("lambda: p.evaluate(np.vstack([good, [1, 1, np.inf, 1, 1]]))",
            "ValueError", "X[4]: invalid dt[2]"),
    "-inf": ("lambda: p.evaluate(-np.inf * good)", "ValueError", "X[0]: invalid dt[0]"),
    "zero interval": ("lambda: p.evaluate(np.vstack([good, [1, 0, 1, 1, 1]]))",
                      "ValueError", "time intervals must be positive, got 0"),
    "negative interval": ("lambda: p.evaluate(-good)", "ValueError",
                          "time intervals must be positive"),
    # dtypes
    "strings": ("lambda: p.evaluate(np.full((2, 5), 'a'))", "TypeError", "real numbers"),
    "complex": ("lambda: p.evaluate(good + 1j)", "TypeError", "complex"),
    "objects": ("lambda: p.evaluate([[1, 2, None, 3, 4]])", "TypeError", "dtype object"),
    "booleans": ("lambda: p.evaluate(np.ones((2, 5), dtype=bool))", "TypeError", "bool"),
    "ragged": ("lambda: p.evaluate([[1, 2], [1, 2, 3]])", "ValueError", ""),
    # files
    "missing scenario": ("lambda: trajswarm.Scenario.from_file('/no/such/scenario.toml')",
                         "FileNotFoundError", "/no/such/scenario.toml"),
    "missing scenario is a ValueError": (
        "lambda: trajswarm.Scenario.from_file('/no/such/scenario.toml')",
        "ValueError", "/no/such/scenario.toml"),
    "missing robot": ("lambda: trajswarm.Robot.from_file('/no/such/robot.urdf')",
                      "FileNotFoundError", "robot.urdf"),
    "missing front": ("lambda: trajswarm.Front.load('/no/such/front.json')",
                      "FileNotFoundError", "front.json"),
    # invalid scenario: the message names the key
    "unknown key": ("lambda: bad_scenario('population = 200', 'populaton = 3')",
                    "ValueError", "populaton"),
    "bad value": ("lambda: bad_scenario('population = 200', 'population = 0')",
                  "ValueError", "population"),
    # backends and options
    "unknown backend": ("lambda: trajswarm.Problem(s, backend='tpu')", "ValueError", "tpu"),
    "plan unknown backend": ("lambda: trajswarm.plan(s, backend='tpu')", "ValueError", "tpu"),
    "budget too small": ("lambda: trajswarm.plan(s, budget=10, backend='cpu')",
                         "ValueError", "budget"),
    "bad algorithm": ("lambda: trajswarm.plan(s, algorithm='best', backend='cpu')",
                      "ValueError", "algorithm"),
    "negative seed": ("lambda: trajswarm.plan(s, seed=-1)", "OverflowError", ""),
    "bad rate": ("lambda: trajswarm.Front.load(front_path).sample(0, rate=-1.0)",
                 "ValueError", "rate"),
    "index out of range": ("lambda: trajswarm.Front.load(front_path).sample(999)",
                           "IndexError", "999"),
    "bad method": ("lambda: trajswarm.Front.load(front_path).select('best')",
                   "ValueError", "knee"),
    "fk wrong dof": ("lambda: s.robot.fk(np.zeros((2, 5)))", "ValueError", "(n, 6)"),
    "fk nan": ("lambda: s.robot.fk(np.full((1, 6), np.nan))", "ValueError", "finite"),
    "ik not rigid": ("lambda: s.robot.ik(np.ones((4, 4)))", "ValueError", "invalid"),
    "rne rows differ": ("lambda: s.robot.rne(np.zeros((2, 6)), np.zeros((1, 6)), np.zeros((2, 6)))",
                        "ValueError", "same number of rows"),
}

SETUP = f"""
import os, tempfile, json
tmp = tempfile.mkdtemp()
PAPER = {str(ROOT / "scenarios" / "paper.toml")!r}
def bad_scenario(old, new):
    path = os.path.join(tmp, "bad.toml")
    text = open(PAPER).read()
    assert old in text
    with open(path, "w") as f:
        f.write(text.replace(old, new))
    return trajswarm.Scenario.from_file(path)
front_path = os.path.join(tmp, "front.json")
with open(front_path, "w") as f:
    f.write(json.dumps({{"front": [{{"dt": [2, 2, 2, 2, 2], "objectives": [10, 1, 1]}}]}}))
"""


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input_raises(name):
    call, kinds, text = CASES[name]
    done = run_python(PRELUDE + SETUP + f"check({call}, ({kinds},), {text!r})\n")
    assert done.returncode == 0, f"crashed or failed: {done.stdout}\n{done.stderr}"
    assert "RAISED" in done.stdout, done.stdout + done.stderr


def test_gpu_backend_without_adapter_is_a_clear_error():
    """No adapter (WGPU_BACKEND names a backend this build lacks): "gpu" raises
    GpuUnavailable, a ValueError with the library's message; "auto" falls back to the CPU."""
    done = run_python(PRELUDE + """
for call in (lambda: trajswarm.Problem(s, backend="gpu"), lambda: trajswarm.plan(s, backend="gpu")):
    try:
        call()
        print("NO ERROR")
    except trajswarm.GpuUnavailable as e:
        assert isinstance(e, ValueError) and "no GPU adapter found" in str(e), str(e)
        print("RAISED")
print(trajswarm.Problem(s, backend="auto").backend)
""", env={"WGPU_BACKEND": "metal"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["RAISED", "RAISED"], done.stdout
    assert done.stdout.split("\n")[2].startswith("cpu"), done.stdout


def test_errors_are_value_errors():
    import trajswarm

    assert issubclass(trajswarm.TrajswarmError, ValueError)
    assert issubclass(trajswarm.FileNotFound, FileNotFoundError)
    assert issubclass(trajswarm.GpuUnavailable, ValueError)
