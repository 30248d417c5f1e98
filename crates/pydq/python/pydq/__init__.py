"""pydq: dual quaternions and the dynamics, control and simulation of spacecraft-mounted
manipulators (the `smm` Rust crates) from Python. numpy float64 arrays in and out.

- ``Quaternion``, ``DualQuaternion``: the algebra of thesis Sec. 2.2.
- ``Model``: a model file, its dynamics (2.96), kinematics and diagnostics.
- ``simulate``, ``read_mcap``, ``Run``: scenario runs and their MCAP logs.
- ``PoseTracker``, ``Reference``: the pose tracker one step at a time, its references;
  ``tracker_settings``: the thesis's tracker settings, for ``PoseTracker.from_settings``.
- ``SmmError``: every error of the Rust crates (a ``ValueError``).
"""

from ._pydq import (
    DualQuaternion,
    Model,
    PoseTracker,
    Quaternion,
    Reference,
    Run,
    SmmError,
    __version__,
    read_mcap,
    simulate,
    tracker_settings,
)

__all__ = [
    "DualQuaternion",
    "Model",
    "PoseTracker",
    "Quaternion",
    "Reference",
    "Run",
    "SmmError",
    "__version__",
    "read_mcap",
    "simulate",
    "tracker_settings",
]
