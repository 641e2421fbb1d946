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
    """pymoo's NSGA-II and its two particle swarms (pymoo has no SMPSO: that one is
    Platypus's; CMOPSO and MOPSO-CD came with pymoo 0.6.2, the pinned version)."""
    from pymoo.algorithms.moo.cmopso import CMOPSO
    from pymoo.algorithms.moo.mopso_cd import MOPSO_CD
    from pymoo.algorithms.moo.nsga2 import NSGA2

    return [
        ("NSGA2", lambda: NSGA2(pop_size=40)),
        ("CMOPSO", lambda: CMOPSO(pop_size=40)),
        ("MOPSO_CD", lambda: MOPSO_CD(pop_size=40)),
    ]


@pytest.mark.parametrize("name,make", algorithms(), ids=[a[0] for a in algorithms()])
def test_pymoo_algorithms_run_unchanged(problem, name, make):
    result = minimize(problem, make(), ("n_eval", 2000), seed=1, verbose=False)
    assert result.F is not None and result.F.shape[1] == 3
    if name != "MOPSO_CD":  # its archive keeps infeasible points of a constrained problem
        assert np.all(result.G <= 0), "pymoo reports only feasible optima"
    F, G = problem.trajswarm.evaluate(result.X)
    assert np.array_equal(result.F, F) and np.array_equal(result.G, G)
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


def test_nsga2_reaches_pymoos_published_baseline(problem):
    """Population 200, 40,000 evaluations: pymoo's baseline is a normalised HV of about 1.2010
    (BENCHMARKS.md, "Fronts against budget"; ideal [3.75, 0, 0], nadir [35, 3.5, 9], reference
    1.1). With pymoo 0.6.2, seeds 1, 2, 3 give 1.20130, 1.20134, 1.20119."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.indicators.hv import HV

    result = minimize(problem, NSGA2(pop_size=200), ("n_eval", 40000), seed=1, verbose=False)
    F = (result.F - np.array([3.75, 0.0, 0.0])) / np.array([35.0 - 3.75, 3.5, 9.0])
    hv = HV(ref_point=np.full(3, 1.1))(F)
    assert hv > 1.2000, hv
