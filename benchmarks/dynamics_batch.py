"""One 0.5 s control step of 1024 REMUS 100 vehicles: the batched env's vectorised substep against the compiled
scalar kernel in a loop (docs/architecture.md, "Dynamics"), in alternating rounds in one process.

Run: ``python -m benchmarks.dynamics_batch``; the same pair is the ``7-dynamics-batch`` group of
``benchmarks/test_speed.py``."""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from benchmarks.workloads import DYNAMICS_KINDS, dynamics_batch


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=100, help="control steps per round (default 100)")
    parser.add_argument("--rounds", type=int, default=7, help="alternating rounds (default 7)")
    parser.add_argument("--vehicles", type=int, default=1024, help="vehicles in the batch (default 1024)")
    args = parser.parse_args(argv)
    calls, rounds, n = args.calls, args.rounds, args.vehicles
    workloads = {kind: dynamics_batch(kind, calls, n) for kind in DYNAMICS_KINDS}
    timings: dict[str, list[float]] = {kind: [] for kind in DYNAMICS_KINDS}
    for run in workloads.values():
        run()  # compilation and caches are not the steady speed
    for _ in range(rounds):
        for kind, run in workloads.items():
            start = time.perf_counter()
            run()
            timings[kind].append((time.perf_counter() - start) / calls)
    for kind, values in timings.items():
        print(f"{kind}: {np.median(values) * 1e3:.3f} ms per control step of {n} vehicles (median of {rounds})")


if __name__ == "__main__":
    main()
