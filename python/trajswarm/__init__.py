"""trajswarm: multi-objective robot trajectory planning from Python.

Plans the time intervals between a robot's via points for three objectives, all minimised:
S1, the total time [s]; S2, the sum of the joints' RMS accelerations [rad/s²]; S3, the sum of
their RMS jerks [rad/s³]; within the joints' angle, velocity, acceleration, jerk and torque
limits. An improved MOPSO with an ε-constraint refinement, evaluated on all CPU cores (float64)
or on a GPU (float32, wgpu).

>>> import trajswarm
>>> front = trajswarm.plan(trajswarm.Scenario.paper(), seed=1)
>>> best = front.select("knee")
>>> samples = front.sample(best, rate=100.0)        # t, q, qd, qdd, qddd, tau
>>> message = front.to_joint_trajectory(best)       # a ROS JointTrajectory as a dict

`Problem` evaluates batches for your own optimiser (`trajswarm.pymoo` wraps it for pymoo);
`Planner` is the planner as ask/tell for an evaluator you own.
"""

from ._errors import FileNotFound, GpuUnavailable, TrajswarmError
from ._native import Front, Planner, Problem, Robot, Scenario, __version__, plan

__all__ = [
    "FileNotFound",
    "Front",
    "GpuUnavailable",
    "Planner",
    "Problem",
    "Robot",
    "Scenario",
    "TrajswarmError",
    "__version__",
    "plan",
]
