"""The GPU backend (float32), where an adapter exists (CI: Mesa's lavapipe); skipped without.

TRAJSWARM_REQUIRE_GPU=1 makes a missing adapter a failure, as for the Rust GPU tests.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import trajswarm


@pytest.fixture(scope="module")
def gpu():
    scenario = trajswarm.Scenario.paper()
    try:
        return scenario, trajswarm.Problem(scenario, backend="gpu")
    except trajswarm.GpuUnavailable as e:
        if os.environ.get("TRAJSWARM_REQUIRE_GPU") == "1":
            pytest.fail(f"TRAJSWARM_REQUIRE_GPU=1 but: {e}")
        pytest.skip(f"no GPU adapter: {e}")


def test_gpu_evaluate_agrees_with_the_cpu(gpu):
    scenario, problem = gpu
    x = np.random.default_rng(9).uniform(scenario.xl, scenario.xu, size=(64, scenario.n_var))
    F, G = problem.evaluate(x)
    Fc, Gc = trajswarm.Problem(scenario, backend="cpu").evaluate(x)
    assert F.shape == Fc.shape and G.shape == Gc.shape
    np.testing.assert_allclose(F, Fc, rtol=1e-4)
    np.testing.assert_allclose(G + 1, Gc + 1, rtol=1e-3, atol=1e-4)
    assert problem.evaluate(np.empty((0, 5)))[0].shape == (0, 3)


def test_gpu_refuses_intervals_beyond_float32(gpu):
    scenario, problem = gpu
    x = np.tile(scenario.xu, (2, 1))
    x[1, 3] = 1e39
    with pytest.raises(ValueError, match="float32"):
        problem.evaluate(x)


def test_gpu_plan_reports_float64_values(gpu):
    scenario, _ = gpu
    front = trajswarm.plan(scenario, budget=2000, population=40, archive=20, backend="gpu")
    assert len(front) == 20 and "cpu" not in front.backend
    F, _ = trajswarm.Problem(scenario, backend="cpu").evaluate(front.dt)
    np.testing.assert_allclose(front.F, F, rtol=1e-12)
