"""Benchmarks of the Python package against the CLI, runs alternated in one session.

    python/.venv/bin/python3 python/bench.py [--rounds 5] [--skip-pymoo]

1. Problem.evaluate on 20,000 random rows against `trajswarm bench --backend cpu --sizes
   20000` (evaluations/s, the median of each side; the ratio should be >= 0.95).
2. plan(Scenario.paper(), seed=1, backend="cpu") against `trajswarm plan --seed 1 --no-plots
   --backend cpu` (wall seconds, the CLI's including its process start and its files; the
   ratio should be <= 1.05).
3. pymoo's NSGA-II (population 200, 40,000 evaluations, seeds 1-3) on
   trajswarm.pymoo.TrajectoryProblem: the normalised hypervolume of its feasible front (as in
   BENCHMARKS.md's "Fronts against budget"), its wall and the part of it spent evaluating.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import trajswarm

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / "target" / "release" / "trajswarm"


def cli_bench() -> float:
    out = subprocess.run(
        [str(CLI), "bench", "--backend", "cpu", "--sizes", "20000", "--repeats", "5"],
        capture_output=True, text=True, check=True,
    ).stdout
    # the table's row for 20000: the CPU's evaluations/s
    for line in out.splitlines():
        cells = line.split()
        if cells and cells[0].replace(",", "") == "20000":
            numbers = [c for c in cells[1:] if re.fullmatch(r"[\d,.]+[kM]?", c)]
            return parse_rate(numbers[0])
    raise RuntimeError(f"no 20000 row in:\n{out}")


def parse_rate(text: str) -> float:
    scale = {"k": 1e3, "M": 1e6}.get(text[-1], 1.0)
    return float(text.rstrip("kM").replace(",", "")) * scale


def py_bench(problem: trajswarm.Problem, x: np.ndarray, repeats: int = 5) -> float:
    problem.evaluate(x)  # warm-up, as the CLI's
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        problem.evaluate(x)
        times.append(time.perf_counter() - t)
    return len(x) / statistics.median(times)


def cli_plan() -> float:
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        subprocess.run(
            [str(CLI), "plan", "--seed", "1", "--no-plots", "--backend", "cpu", "--out", out],
            capture_output=True, check=True,
        )
        return time.perf_counter() - t


def py_plan(scenario: trajswarm.Scenario) -> float:
    t = time.perf_counter()
    trajswarm.plan(scenario, seed=1, backend="cpu")
    return time.perf_counter() - t


# The normalisation of BENCHMARKS.md's "Fronts against budget" (examples/front_quality.rs):
# ideal [3.75, 0, 0], nadir [35, 3.5, 9], reference 1.1 per objective (at most 1.331).
IDEAL = np.array([3.75, 0.0, 0.0])
NADIR = np.array([35.0, 3.5, 9.0])


def normalised_hv(F: np.ndarray) -> float:
    from pymoo.indicators.hv import HV

    return float(HV(ref_point=np.full(3, 1.1))((F - IDEAL) / (NADIR - IDEAL)))


def pymoo_runs(seeds: list[int]) -> None:
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    from trajswarm.pymoo import TrajectoryProblem

    class Timed(TrajectoryProblem):
        spent = 0.0

        def _evaluate(self, x, out, *args, **kwargs):
            t = time.perf_counter()
            super()._evaluate(x, out, *args, **kwargs)
            Timed.spent += time.perf_counter() - t

    scenario = trajswarm.Scenario.paper()
    problem = Timed(scenario, backend="cpu")
    for seed in seeds:
        Timed.spent = 0.0
        t = time.perf_counter()
        result = minimize(problem, NSGA2(pop_size=200), ("n_eval", 40000), seed=seed)
        wall = time.perf_counter() - t
        F = result.F if result.F is not None else np.empty((0, 3))
        print(f"pymoo NSGA-II seed {seed}: {len(F)} feasible points, normalised HV "
              f"{normalised_hv(F):.6f}, wall {wall:.2f} s of which evaluate {Timed.spent:.2f} s",
              flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--skip-pymoo", action="store_true")
    args = ap.parse_args()
    scenario = trajswarm.Scenario.paper()
    problem = trajswarm.Problem(scenario, backend="cpu")
    x = np.random.default_rng(1).uniform(scenario.xl, scenario.xu, size=(20000, scenario.n_var))
    cli_rates, py_rates, cli_walls, py_walls = [], [], [], []
    for r in range(args.rounds):
        cli_rates.append(cli_bench())
        py_rates.append(py_bench(problem, x))
        cli_walls.append(cli_plan())
        py_walls.append(py_plan(scenario))
        print(f"round {r + 1}: evaluate {py_rates[-1]:,.0f}/s vs CLI bench {cli_rates[-1]:,.0f}/s;"
              f" plan {py_walls[-1]:.3f} s vs CLI {cli_walls[-1]:.3f} s", flush=True)
    ce, pe = statistics.median(cli_rates), statistics.median(py_rates)
    cp, pp = statistics.median(cli_walls), statistics.median(py_walls)
    re_ = statistics.median(p / c for p, c in zip(py_rates, cli_rates))
    rp = statistics.median(p / c for p, c in zip(py_walls, cli_walls))
    print(f"evaluate, 20,000 rows: {pe:,.0f}/s against {ce:,.0f}/s = {pe / ce:.3f}; median of the "
          f"rounds' ratios {re_:.3f} (target >= 0.95)")
    print(f"plan, paper seed 1: {pp:.3f} s against {cp:.3f} s = {pp / cp:.3f}; median of the "
          f"rounds' ratios {rp:.3f} (target <= 1.05)")
    if not args.skip_pymoo:
        front = trajswarm.plan(scenario, seed=1, backend="cpu")
        print(f"trajswarm plan seed 1: normalised HV {normalised_hv(front.F[front.feasible]):.6f}")
        pymoo_runs([1, 2, 3])


if __name__ == "__main__":
    main()
