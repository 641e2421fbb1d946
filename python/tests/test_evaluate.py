"""Problem.evaluate against `trajswarm eval`, bit for bit; Scenario and Problem attributes."""

from __future__ import annotations

import json

import numpy as np
import pytest

import trajswarm
from conftest import json_lines, run_cli

CATEGORIES = ["angle", "velocity", "acceleration", "jerk", "torque"]


@pytest.fixture(scope="module")
def paper() -> trajswarm.Scenario:
    return trajswarm.Scenario.paper()


@pytest.fixture(scope="module")
def problem(paper) -> trajswarm.Problem:
    return trajswarm.Problem(paper, backend="cpu")


def random_rows(scenario: trajswarm.Scenario, n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(scenario.xl, scenario.xu, size=(n, scenario.n_var))


def test_version_and_sizes(paper, problem):
    assert trajswarm.__version__ == "0.1.0"
    assert paper.name == "paper"
    assert paper.robot.dof == 6 and len(paper.joint_names) == 6
    assert paper.n_var == 5 and problem.n_var == 5
    assert problem.n_obj == 3
    assert problem.n_ieq_constr == 5 * 6
    assert np.array_equal(problem.xl, paper.xl) and np.array_equal(problem.xu, paper.xu)
    assert np.all(paper.xl > 0) and np.all(paper.xu > paper.xl)
    assert problem.backend.startswith("cpu")


def test_evaluate_equals_cli_eval_bit_for_bit(cli, paper, problem):
    x = random_rows(paper, 1000)
    F, G = problem.evaluate(x)
    assert F.shape == (1000, 3) and G.shape == (1000, 30)
    assert F.dtype == np.float64 and G.dtype == np.float64
    stdin = "".join(json.dumps({"dt": row.tolist()}) + "\n" for row in x)
    answers = json_lines(run_cli(cli, "eval", "--backend", "cpu", stdin=stdin))
    assert len(answers) == 1000
    cli_f = np.array([a["objectives"] for a in answers])
    cli_ratios = np.array([sum((a["ratios"][c] for c in CATEGORIES), []) for a in answers])
    cli_feasible = np.array([a["feasible"] for a in answers])
    # bit for bit: the same float64 values, not close ones
    assert np.array_equal(F, cli_f)
    assert np.array_equal(G + 1.0, cli_ratios)
    assert np.array_equal(np.all(G <= 0, axis=1), cli_feasible)
    assert 0 < cli_feasible.sum() < 1000


def test_layouts_and_dtypes_give_the_same_answer(paper, problem):
    x = random_rows(paper, 40, seed=3)
    F, G = problem.evaluate(x)
    fortran = np.asfortranarray(x)
    strided = np.repeat(x, 2, axis=0)[::2]
    for other in (fortran, strided, x.tolist()):
        F2, G2 = problem.evaluate(other)
        assert np.array_equal(F, F2) and np.array_equal(G, G2)
    # float32 is converted (to the float64 of each float32 value)
    F32, _ = problem.evaluate(x.astype(np.float32))
    assert np.array_equal(F32, problem.evaluate(x.astype(np.float32).astype(np.float64))[0])
    # integers are converted
    Fi, _ = problem.evaluate(np.full((2, 5), 2, dtype=np.int64))
    assert np.array_equal(Fi, problem.evaluate(np.full((2, 5), 2.0))[0])


def test_empty_batch_gives_empty_arrays(problem):
    for empty in (np.empty((0, 5)), np.empty((0,)), []):
        F, G = problem.evaluate(empty)
        assert F.shape == (0, 3) and G.shape == (0, 30)
        assert F.dtype == np.float64


def test_evaluate_rows_are_independent(paper, problem):
    x = random_rows(paper, 300, seed=5)
    F, G = problem.evaluate(x)
    F1, G1 = problem.evaluate(x[123:124])
    assert np.array_equal(F[123:124], F1) and np.array_equal(G[123:124], G1)
