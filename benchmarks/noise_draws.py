"""How the batched env's per-sub-env normals could be drawn: numpy's call per generator against a loop compiled by
numba over a typed ``List`` of the generators (docs/speed.md, the Hard variants' cold rate; not used by auvbench).

numba compiles ``Generator.standard_normal()`` itself and advances the generator's own state, so the loop gives the
values numpy gives, which this script checks on every generator before timing. Prints the time per value of each
way, for 1024 generators and 36 values each (a Hard sub-env's step: range and bearing of 18 obstacles), and what
building the typed list costs in this process (numba compiles or loads the list's code on first use).
Run: ``python -m benchmarks.noise_draws``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generators", type=int, default=1024)
    parser.add_argument("--values", type=int, default=36, help="normals per generator per round")
    parser.add_argument("--rounds", type=int, default=30)
    args = parser.parse_args(argv)
    import numba
    from numba.typed import List

    @numba.njit
    def draw(generators: List, out: np.ndarray) -> None:
        for row in range(out.shape[0]):
            generator = generators[row]
            for column in range(out.shape[1]):
                out[row, column] = generator.standard_normal()

    n, k = args.generators, args.values
    start = time.perf_counter()
    generators = List([np.random.default_rng(seed) for seed in range(n)])
    print(f"typed List of {n} generators built in {time.perf_counter() - start:.2f} s (first use in this process)")
    numpy_side = [np.random.default_rng(seed) for seed in range(n)]
    for _ in range(2):  # the first call compiles the loop; the second continues the same streams
        compiled = np.empty((n, k))
        draw(generators, compiled)
        same = all(np.array_equal(compiled[i], numpy_side[i].standard_normal(k)) for i in range(n))
        assert same, "numba's normals differ from numpy's"
    print(f"numba's values equal numpy's on all {n} generators")
    buffer = np.empty((n, k))
    timings: dict[str, list[float]] = {"numpy, one call per generator": [], "numba, one compiled loop": []}
    for _ in range(args.rounds):  # interleaved, minimum over rounds
        start = time.perf_counter()
        for row, generator in enumerate(numpy_side):
            generator.standard_normal(out=buffer[row])
        timings["numpy, one call per generator"].append(time.perf_counter() - start)
        start = time.perf_counter()
        draw(generators, buffer)
        timings["numba, one compiled loop"].append(time.perf_counter() - start)
    for name, seconds in timings.items():
        print(f"{name}: {min(seconds) / (n * k) * 1e9:.1f} ns a value ({min(seconds) * 1e3:.3f} ms a round)")


if __name__ == "__main__":
    main()
