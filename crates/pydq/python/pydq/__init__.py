"""pydq: dual quaternions and the dynamics, control and simulation of spacecraft-mounted
manipulators (the `smm` Rust crates) from Python. numpy float64 arrays in and out.

- ``Quaternion``, ``DualQuaternion``: the algebra of thesis Sec. 2.2.
- ``Model``: a model file, its dynamics (2.96), kinematics and diagnostics.
- ``Kinematics``: one state's forward kinematics, computed once by ``update(x)`` (returning
  nothing, as Pinocchio's ``forwardKinematics``) and read many times: poses, Jacobians.
- ``Scenario``: a scenario as a value (files, TOML text, dicts, overrides by dotted keys).
- ``simulate``, ``read_mcap``, ``Run``: scenario runs and their MCAP logs.
- ``campaign``, ``Campaign`` and the distributions ``uniform``, ``normal``, ``log_uniform``,
  ``choice``, ``grid``: many runs on any ``concurrent.futures.Executor`` (Dask, …), one row each.
- ``tasks``: sampled tasks for campaigns (initial configurations away from singularities,
  reachable circles and point-to-point moves), reproducible from a seed.
- ``PoseTracker``, ``Reference``: the pose tracker one step at a time, its references;
  ``tracker_settings``: the thesis's tracker settings, for ``PoseTracker.from_settings``.
- ``SmmError``: every error of the Rust crates (a ``ValueError``).

Every value pickles and deep-copies (``Model``, ``Kinematics``, ``Scenario``, ``Quaternion``,
``DualQuaternion``, ``Reference``, ``Run``, ``SmmError``); ``PoseTracker``, which holds a
controller's state, refuses to, saying what to pickle instead.
"""

import copyreg as _copyreg

from ._pydq import (
    DualQuaternion,
    Kinematics,
    Model,
    PoseTracker,
    Quaternion,
    Reference,
    Run,
    Scenario,
    SmmError,
    __version__,
    read_mcap,
    simulate,
    tracker_settings,
)
from . import campaign as _campaign
from . import tasks
from .campaign import Campaign, campaign, choice, grid, log_uniform, normal, uniform


def _refuse(what, instead):
    def reduce(obj):
        raise TypeError(f"a pydq.{what} cannot be pickled or copied: {instead}")

    return reduce


# Objects that hold a controller's state: what rebuilds them pickles.
_copyreg.pickle(
    PoseTracker,
    _refuse(
        "PoseTracker",
        "it holds the controller's state; pickle its Model and settings "
        "(pydq.tracker_settings()) and build it again with PoseTracker.from_settings",
    ),
)

__all__ = [
    *_campaign.__all__,
    "DualQuaternion",
    "Kinematics",
    "Model",
    "PoseTracker",
    "Quaternion",
    "Reference",
    "Run",
    "Scenario",
    "SmmError",
    "__version__",
    "read_mcap",
    "simulate",
    "tasks",
    "tracker_settings",
]
