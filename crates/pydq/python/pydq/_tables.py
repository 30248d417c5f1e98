"""``Run.to_pandas``: a run's fields as one pandas DataFrame (pandas is imported only here)."""

import numpy as np


def _labels(run, name, shape):
    """The column labels of field ``name`` whose rows have ``shape``."""
    named = {
        "gamma": run.coordinate_names,
        "gamma_dot": run.coordinate_names,
        "joint_actuation": run.coordinate_names,
        "barrier_h": run.barrier_names,
        "barrier_value": run.barrier_names,
        "body_poses": run.body_names,
        "joint_frame_poses": run.joint_names,
    }.get(name, [])
    if not shape:
        return [name]
    first = [f".{n}" for n in named] if len(named) == shape[0] else [f"[{i}]" for i in range(shape[0])]
    rest = [""]
    for n in shape[1:]:
        rest = [f"{r}[{k}]" for r in rest for k in range(n)]
    return [f"{name}{a}{b}" for a in first for b in rest]


def run_frame(run):
    """One column per scalar of each field, indexed by ``t``; text fields as object columns."""
    import pandas as pd

    columns = {}
    for name in run.fields:
        value = run[name]
        if isinstance(value, list):
            columns[name] = value
            continue
        flat = np.asarray(value).reshape(len(run), -1)
        for label, column in zip(_labels(run, name, value.shape[1:]), flat.T):
            columns[label] = column
    return pd.DataFrame(columns, index=pd.Index(run.t, name="t"))
