"""Pinocchio's ABA on the Pinocchio twin of one of our models, timed from Python.

    cargo build --release --example dynamics_oracle
    .venv/bin/python benches/pinocchio_aba.py [models/ur10e_rail.toml] [--calls 10000]

Builds the twin from the JSON of `examples/dynamics_oracle` (the same twin the oracle test
checks), then reports the median time per call of `pin.aba` on one random sample, and of a
trivial pin call (`pin.Motion.Zero()`) as the Python call overhead. Pinocchio's C++-side time
is not reachable from Python; the difference of the two medians estimates it.
Not run in CI: timings on this shared 2-core machine drift ±30%.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import timeit
from pathlib import Path

import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import pinocchio_twin as pt  # noqa: E402


def median_per_call(stmt, calls: int, repeats: int = 15) -> float:
    """Median over `repeats` runs of the mean time of one call in a run of `calls` calls [s]."""
    timer = timeit.Timer(stmt)
    return statistics.median(t / calls for t in timer.repeat(repeat=repeats, number=calls))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", nargs="?", default=str(ROOT / "models" / "ur10e_rail.toml"))
    parser.add_argument("--calls", type=int, default=10000)
    args = parser.parse_args()

    binary = ROOT / "target" / "release" / "examples" / "dynamics_oracle"
    out = subprocess.run(
        [str(binary), args.model, "--samples", "1", "--seed", "1"],
        check=True,
        capture_output=True,
        text=True,
    )
    data = json.loads(out.stdout)
    twin = pt.Twin(data["model"])
    sample = data["samples"][0]
    q, v = twin.configuration(sample), twin.velocity(sample)
    tau = twin.torque(q, sample)
    model, pdata = twin.model, twin.data

    aba = median_per_call(lambda: pin.aba(model, pdata, q, v, tau), args.calls)
    trivial = median_per_call(lambda: pin.Motion.Zero(), args.calls)
    print(f"model {data['name']}: {model.nq} q, {model.nv} v, {model.njoints - 1} joints")
    print(f"pin.aba from Python:        {aba * 1e6:7.3f} us (median of 15 x {args.calls} calls)")
    print(f"trivial pin call overhead:  {trivial * 1e6:7.3f} us (pin.Motion.Zero())")
    print(f"ABA less call overhead:     {(aba - trivial) * 1e6:7.3f} us")


if __name__ == "__main__":
    main()
