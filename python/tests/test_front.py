"""Front.select / sample / to_joint_trajectory / load, and Robot, against the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

import trajswarm
from conftest import json_lines, run_cli


@pytest.fixture(scope="module")
def planned(cli, tmp_path_factory):
    """A small CLI run and its front.json, loaded."""
    out = tmp_path_factory.mktemp("front")
    run_cli(cli, "plan", "--seed", "4", "--budget", "6000", "--archive", "30",
            "--backend", "cpu", "--no-plots", "--out", str(out))
    return out / "front.json", trajswarm.Front.load(out / "front.json")


def test_load_reads_the_cli_file(planned):
    path, front = planned
    doc = json.loads(path.read_text())
    assert len(front) == 30 == len(doc["front"])
    assert np.array_equal(front.F, np.array([e["objectives"] for e in doc["front"]]))
    assert np.array_equal(front.dt, np.array([e["dt"] for e in doc["front"]]))
    assert front.hypervolume == doc["hypervolume"]
    assert front.evaluations == doc["evaluations"]
    assert front.seed == 4 and not front.interrupted
    assert front.joint_names == trajswarm.Scenario.paper().joint_names


@pytest.mark.parametrize("args", [
    ("knee", {}, ["--method", "knee"]),
    ("weighted", {"weights": [1.0, 2.0, 0.5]}, ["--method", "weighted", "--weights", "1,2,0.5"]),
    ("ideal", {}, ["--method", "ideal"]),
    ("constrained", {"max_s2": 2.0}, ["--method", "constrained", "--max-s2", "2.0"]),
])
def test_select_equals_cli_select(cli, planned, args):
    path, front = planned
    method, kwargs, flags = args
    line = json_lines(run_cli(cli, "select", str(path), *flags))[0]
    assert front.select(method, **kwargs) == line["index"]


def test_sample_equals_cli_export(cli, planned, tmp_path):
    path, front = planned
    i = front.select("knee")
    out = tmp_path / "samples.json"
    run_cli(cli, "export", str(path), "--index", str(i), "--rate", "100", "--format", "json",
            "--out", str(out))
    doc = json.loads(out.read_text())
    s = front.sample(i, rate=100.0)
    assert set(s) == {"t", "q", "qd", "qdd", "qddd", "tau"}
    assert np.array_equal(s["t"], np.array(doc["t"]))
    for key in ("q", "qd", "qdd", "qddd", "tau"):
        assert s[key].shape == (len(doc["t"]), 6)
        assert np.array_equal(s[key], np.array(doc[key])), key
    assert s["t"][-1] == pytest.approx(front.times[i][-1])


def test_joint_trajectory_equals_cli_export(cli, planned, tmp_path):
    path, front = planned
    for rate in (None, 50.0):
        out = tmp_path / "jt.json"
        flags = ["--rate", str(rate)] if rate else []
        run_cli(cli, "export", str(path), "--index", "3", "--format", "joint-trajectory",
                *flags, "--out", str(out))
        assert front.to_joint_trajectory(3, rate=rate) == json.loads(out.read_text())
    jt = front.to_joint_trajectory(3)
    assert len(jt["points"]) == 6 and jt["joint_names"] == front.joint_names


def test_robot_equals_cli_tools(cli):
    robot = trajswarm.Robot.puma560()
    assert robot.dof == 6 and len(robot.joint_names) == 6
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.5, 1.5, size=(20, 6))
    T = robot.fk(q)
    assert T.shape == (20, 4, 4)
    cli_t = json_lines(run_cli(cli, "fk", stdin="".join(
        json.dumps({"q": row.tolist()}) + "\n" for row in q)))
    assert np.array_equal(T, np.array([a["T"] for a in cli_t]))
    qd, qdd = rng.normal(size=(20, 6)), rng.normal(size=(20, 6))
    tau = robot.rne(q, qd, qdd)
    cli_tau = json_lines(run_cli(cli, "rne", stdin="".join(
        json.dumps({"q": a.tolist(), "qd": b.tolist(), "qdd": c.tolist()}) + "\n"
        for a, b, c in zip(q, qd, qdd))))
    assert np.array_equal(tau, np.array([a["tau"] for a in cli_tau]))
    sols = robot.ik(T[0])
    cli_ik = json_lines(run_cli(cli, "ik", stdin=json.dumps({"T": T[0].tolist()}) + "\n"))
    assert np.array_equal(sols, np.array(cli_ik[0]["solutions"]))
    assert sols.shape[1] == 6 and sols.shape[0] >= 1
    # every solution reaches the pose
    assert np.allclose(robot.fk(sols), T[0], atol=1e-9)
    # out of reach: no solution
    far = np.eye(4)
    far[0, 3] = 100.0
    assert robot.ik(far).shape == (0, 6)


def test_robot_from_file_and_scenario_from_file():
    from conftest import ROOT

    robots = sorted((ROOT / "examples" / "robots").glob("*.toml"))
    assert robots
    for path in robots:
        r = trajswarm.Robot.from_file(path)
        assert r.dof == len(r.joint_names) >= 1
    scenario = trajswarm.Scenario.from_file(ROOT / "scenarios" / "paper.toml")
    assert scenario.name == "paper" and scenario.n_var == 5
