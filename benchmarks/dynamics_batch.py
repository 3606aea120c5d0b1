"""One 0.5 s control step of 1024 REMUS 100 vehicles: the batched env's vectorised substep against the compiled
scalar kernel in a loop (docs/architecture.md, "Dynamics"), in alternating rounds in one process.

Run: ``python -m benchmarks.dynamics_batch``; the same pair is the ``7-dynamics-batch`` group of
``benchmarks/test_speed.py``."""

from __future__ import annotations

import time

import numpy as np

from benchmarks.workloads import DYNAMICS_KINDS, dynamics_batch


def main(calls: int = 100, rounds: int = 7, n: int = 1024) -> None:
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
