#!/usr/bin/env python3
"""Compares two smm MCAP logs message by message: same topics, log times and JSON content,
in file order, leaving out the fields that measure wall time (`solve_time_us`, `wall_time`,
`real_time_factor`). A refactoring that must not change what a run computes keeps every
bundled scenario's log the same:

    .venv/bin/python scripts/compare_logs.py before.mcap after.mcap [TOPIC ...]

TOPICs given are left out of the comparison. Prints `same: N messages`, or the first
difference and exits 1. Reads with the official `mcap` package (in .venv after
./scripts/test)."""

from __future__ import annotations

import json
import sys

from mcap.reader import make_reader

TIMING = {"solve_time_us", "wall_time", "real_time_factor"}


def without_timing(value):
    """`value` with the timing fields removed at every depth."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def messages(path: str, ignored: set[str]) -> list[tuple[str, int, object]]:
    """(topic, log time, JSON without timing) of every message of the log, in file order."""
    with open(path, "rb") as f:
        return [
            (channel.topic, message.log_time, without_timing(json.loads(message.data)))
            for _, channel, message in make_reader(f, validate_crcs=True).iter_messages(
                log_time_order=False
            )
            if channel.topic not in ignored
        ]


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    ignored = set(sys.argv[3:])
    a, b = messages(sys.argv[1], ignored), messages(sys.argv[2], ignored)
    if a == b:
        print(f"same: {len(a)} messages")
        return 0
    print(f"differ: {len(a)} and {len(b)} messages")
    for x, y in zip(a, b):
        if x != y:
            print(f"first difference: {x[0]} at {x[1]} ns / {y[0]} at {y[1]} ns")
            print(json.dumps(x[2])[:400])
            print(json.dumps(y[2])[:400])
            break
    return 1


if __name__ == "__main__":
    sys.exit(main())
