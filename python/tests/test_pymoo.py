"""The pymoo adapter: pymoo's own NSGA-II, SMPSO and CMOPSO run on it unchanged."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import trajswarm

pymoo = pytest.importorskip("pymoo")

from pymoo.optimize import minimize  # noqa: E402

from trajswarm.pymoo import TrajectoryProblem  # noqa: E402


@pytest.fixture(scope="module")
def problem():
    return TrajectoryProblem(trajswarm.Scenario.paper(), backend="cpu")


def test_problem_shape(problem):
    assert problem.n_var == 5 and problem.n_obj == 3 and problem.n_ieq_constr == 30
    assert not problem.elementwise
    x = np.tile(problem.xu, (7, 1))
    out = problem.evaluate(x, return_as_dictionary=True)
    F, G = trajswarm.Problem(trajswarm.Scenario.paper(), backend="cpu").evaluate(x)
    assert np.array_equal(out["F"], F) and np.array_equal(out["G"], G)


def algorithms():
    from pymoo.algorithms.moo.nsga2 import NSGA2

    found = [("NSGA2", lambda: NSGA2(pop_size=40))]
    try:
        from pymoo.algorithms.moo.smpso import SMPSO

        found.append(("SMPSO", lambda: SMPSO(pop_size=40)))
    except ImportError:
        pass
    try:
        from pymoo.algorithms.moo.cmopso import CMOPSO

        found.append(("CMOPSO", lambda: CMOPSO(pop_size=40)))
    except ImportError:
        pass
    return found


@pytest.mark.parametrize("name,make", algorithms(), ids=[a[0] for a in algorithms()])
def test_pymoo_algorithms_run_unchanged(problem, name, make):
    result = minimize(problem, make(), ("n_eval", 2000), seed=1, verbose=False)
    assert result.F is not None and result.F.shape[1] == 3
    assert np.all(result.G <= 0), "pymoo reports only feasible optima"
    assert np.all(result.X >= problem.xl) and np.all(result.X <= problem.xu)


def test_trajswarm_imports_without_pymoo():
    code = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name == "pymoo" or name.startswith("pymoo."):
            raise ImportError("blocked")
sys.meta_path.insert(0, Block())
import trajswarm
trajswarm.Problem(trajswarm.Scenario.paper(), backend="cpu")
try:
    import trajswarm.pymoo
except ImportError as e:
    assert "pip install" in str(e), str(e)
    print("OK")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and "OK" in done.stdout, done.stderr
