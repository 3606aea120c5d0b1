"""Fit the Nomoto K and T to the remus100 model: ``python -m auvbench.dynamics.fit_nomoto``.

Both models start in straight cruise and get a rudder step command; the yaw rate is sampled at
every 0.5 s control step for ``duration`` s. The Nomoto response from rest is linear in K, so for
each T the least-squares K is closed-form, K(T) = <g_T, r> / <g_T, g_T> with g_T the response for
K = 1; T is then found by golden-section search on the residual. The default fit uses the 15 and
20 deg steps, the rudder range that SPEC §2 characterises by turning radius; remus100's turn rate
per rudder angle falls as the rudder grows (the vehicle slows and the quadratic cross-flow drag
grows), so no single K fits the whole range: the printed table shows the error at each angle.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

from auvbench.dynamics.behaviour import DT, run, steady_turn
from auvbench.dynamics.models import get_model
from auvbench.dynamics.nomoto import NomotoParams


def _yaw_rates(model_name: str, rudder_rad: float, n_steps: int, params: NomotoParams | None = None) -> list[float]:
    model = get_model(model_name, params)
    return [state.r for state in run(model, model.initial_state(), [rudder_rad] * n_steps)]


def fit(angles_deg: Sequence[float] = (15.0, 20.0), duration: float = 60.0) -> tuple[float, float, float]:
    """Least-squares (K in 1/s, T in s, rms yaw-rate error in rad/s) over the rudder steps ``angles_deg``."""
    n_steps = round(duration / DT)
    angles = [math.radians(a) for a in angles_deg]
    target = [r for a in angles for r in _yaw_rates("remus100", a, n_steps)]

    def best_gain(time_constant: float) -> tuple[float, float]:
        unit = NomotoParams(gain=1.0, time_constant=time_constant)
        g = [r for a in angles for r in _yaw_rates("nomoto", a, n_steps, unit)]
        gain = sum(gi * ri for gi, ri in zip(g, target, strict=True)) / sum(gi * gi for gi in g)
        residual = sum((gain * gi - ri) ** 2 for gi, ri in zip(g, target, strict=True))
        return gain, residual

    # Golden-section search on log T over [0.05 s, 50 s]; the residual is unimodal there.
    lo, hi = math.log(0.05), math.log(50.0)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fc, fd = best_gain(math.exp(c))[1], best_gain(math.exp(d))[1]
    while hi - lo > 1e-7:
        if fc < fd:
            hi, d, fd = d, c, fc
            c = hi - ratio * (hi - lo)
            fc = best_gain(math.exp(c))[1]
        else:
            lo, c, fc = c, d, fd
            d = lo + ratio * (hi - lo)
            fd = best_gain(math.exp(d))[1]
    time_constant = math.exp(0.5 * (lo + hi))
    gain, residual = best_gain(time_constant)
    return gain, time_constant, math.sqrt(residual / len(target))


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--angles", type=float, nargs="+", default=[15.0, 20.0], help="rudder steps, deg")
    parser.add_argument("--duration", type=float, default=60.0, help="length of each step response, s")
    args = parser.parse_args(argv)
    gain, time_constant, rms = fit(args.angles, args.duration)
    angles = ", ".join(f"{a:g}" for a in args.angles)
    print(
        f"fitted on {angles} deg rudder steps: K = {gain:.5f} 1/s, T = {time_constant:.5f} s "
        f"(rms yaw-rate error {rms:.5f} rad/s)"
    )
    reference = get_model("remus100")
    fitted = get_model("nomoto", NomotoParams(gain=gain, time_constant=time_constant))
    print("rudder_deg  r_remus100  r_nomoto  error_%  radius_remus100_m  radius_nomoto_m")
    for rudder_deg in (5.0, 10.0, 15.0, 20.0):
        r_ref, _, radius_ref = steady_turn(reference, rudder_deg)
        r_fit, _, radius_fit = steady_turn(fitted, rudder_deg)
        print(
            f"{rudder_deg:10.0f}  {r_ref:10.5f}  {r_fit:8.5f}  {100 * (r_fit / r_ref - 1):7.2f}"
            f"  {radius_ref:17.2f}  {radius_fit:15.2f}"
        )


if __name__ == "__main__":
    main()
