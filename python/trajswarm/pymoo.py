"""pymoo adapter: the trajectory problem as a vectorised ``pymoo.core.problem.Problem``.

pymoo is optional (``pip install ./python[pymoo]``); ``import trajswarm`` never needs it, and
this module raises ImportError, saying how to install it, only when it is imported without it.

>>> from pymoo.algorithms.moo.nsga2 import NSGA2
>>> from pymoo.optimize import minimize
>>> import trajswarm
>>> from trajswarm.pymoo import TrajectoryProblem
>>> problem = TrajectoryProblem(trajswarm.Scenario.paper(), backend="cpu")
>>> result = minimize(problem, NSGA2(pop_size=200), ("n_eval", 40000), seed=1)
"""

from __future__ import annotations

from typing import Any

try:
    from pymoo.core.problem import Problem as _PymooProblem
except ImportError as _missing:  # pragma: no cover - exercised only without pymoo
    raise ImportError(
        "trajswarm.pymoo needs pymoo: pip install 'pymoo>=0.6.2' (or ./python[pymoo])"
    ) from _missing

from ._native import Problem, Scenario

__all__ = ["TrajectoryProblem"]


class TrajectoryProblem(_PymooProblem):
    """A scenario's trajectory problem for pymoo: ``elementwise=False``, the whole population
    evaluated in one call of :meth:`trajswarm.Problem.evaluate` (all cores, the GIL released).

    Decision variables are the time intervals [s] within ``xl``/``xu``; ``out["F"]`` holds S1
    [s], S2 [rad/s²] and S3 [rad/s³], ``out["G"]`` the constraints (≤ 0 is satisfied), so
    pymoo's NSGA-II, SMPSO or CMOPSO run on it unchanged.
    """

    def __init__(self, scenario: Scenario, backend: str = "auto", **kwargs: Any) -> None:
        """The problem of ``scenario``, evaluated by ``backend`` ("cpu", "gpu" or "auto")."""
        self.trajswarm = Problem(scenario, backend=backend)
        super().__init__(
            n_var=self.trajswarm.n_var,
            n_obj=self.trajswarm.n_obj,
            n_ieq_constr=self.trajswarm.n_ieq_constr,
            xl=self.trajswarm.xl,
            xu=self.trajswarm.xu,
            elementwise=False,
            **kwargs,
        )

    def _evaluate(self, x: Any, out: dict, *args: Any, **kwargs: Any) -> None:
        """Evaluates the population ``x`` (n, n_var) into ``out["F"]`` and ``out["G"]``."""
        out["F"], out["G"] = self.trajswarm.evaluate(x)
