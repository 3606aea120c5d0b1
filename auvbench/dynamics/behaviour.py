"""Measured behaviour of the dynamics models (SPEC §2 expectations): ``python -m auvbench.dynamics.behaviour``.

Prints the markdown table of docs/dynamics.md; a test checks that the doc holds exactly this output.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

from auvbench.dynamics.models import MODEL_NAMES, VehicleModel, get_model
from auvbench.dynamics.state import VehicleState

DT = 0.5  # control step, s
SUBSTEPS = 5


def run(
    model: VehicleModel,
    state: VehicleState,
    commands_rad: list[float],
    current_xy: tuple[float, float] = (0.0, 0.0),
    substeps: int = SUBSTEPS,
) -> list[VehicleState]:
    """The states after each control step of ``DT`` s, one per command."""
    states = []
    for command in commands_rad:
        state = model.step(state, command, current_xy, DT, substeps)
        states.append(state)
    return states


def steady_speed(model: VehicleModel, duration: float = 120.0) -> float:
    """Speed over ground (m/s) after ``duration`` s of zero rudder, starting from rest."""
    rest = VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    final = run(model, rest, [0.0] * round(duration / DT))[-1]
    return math.hypot(final.u, final.v)


def steady_turn(model: VehicleModel, rudder_deg: float, duration: float = 300.0) -> tuple[float, float, float]:
    """(yaw rate rad/s, speed m/s, turning radius m = speed / yaw rate) after ``duration`` s of rudder."""
    final = run(model, model.initial_state(), [math.radians(rudder_deg)] * round(duration / DT))[-1]
    speed = math.hypot(final.u, final.v)
    return final.r, speed, speed / final.r


def drift(
    model: VehicleModel, current_xy: tuple[float, float], duration: float = 60.0, moving_with_water: bool = True
) -> tuple[float, float]:
    """Displacement (m) beyond the still-water straight run after ``duration`` s of zero rudder.

    With ``moving_with_water`` the vehicle starts at cruise relative to the water (v_r = 0);
    otherwise at cruise over ground with zero sway, so the current first has to drag it along.
    """
    start = model.initial_state(current_xy=current_xy if moving_with_water else (0.0, 0.0))
    final = run(model, start, [0.0] * round(duration / DT), current_xy)[-1]
    return final.x - model.cruise_speed * duration, final.y


def bang_bang(n_steps: int, hold_steps: int = 10) -> list[float]:
    """Full-rudder commands (rad, +-delta_max) switching sign every ``hold_steps`` control steps."""
    delta_max = get_model(MODEL_NAMES[0]).delta_max
    return [delta_max * (1.0 if (k // hold_steps) % 2 == 0 else -1.0) for k in range(n_steps)]


def rk4_error(model: VehicleModel, duration: float = 60.0, reference_substeps: int = 100) -> float:
    """Largest position gap (m) over ``duration`` s of bang-bang rudder: 5 RK4 substeps vs ``reference_substeps``."""
    commands = bang_bang(round(duration / DT))
    coarse = run(model, model.initial_state(), commands)
    fine = run(model, model.initial_state(), commands, substeps=reference_substeps)
    return max(math.hypot(a.x - b.x, a.y - b.y) for a, b in zip(coarse, fine, strict=True))


def rudder_fraction(model: VehicleModel, elapsed: float = 0.1) -> float:
    """Actual rudder angle as a fraction of a step command after ``elapsed`` s."""
    command = 0.5 * model.delta_max
    state = model.step(model.initial_state(), command, (0.0, 0.0), elapsed, 1)
    return state.delta / command


def behaviour_table() -> str:
    """The markdown table of measured behaviour, one column per model."""
    models = [get_model(name) for name in MODEL_NAMES]
    turns = {deg: [steady_turn(m, deg) for m in models] for deg in (5.0, 10.0, 15.0, 20.0)}
    rows = [
        ("steady speed from rest, zero rudder, 120 s (m/s)", "1.5 ± 0.05", [f"{steady_speed(m):.4f}" for m in models]),
    ]
    expected_radius = {15.0: "about 21", 20.0: "about 17"}
    for deg, results in turns.items():
        rows.append(
            (
                f"steady turning radius, {deg:g} deg rudder (m)",
                expected_radius.get(deg, ""),
                [f"{t[2]:.2f}" for t in results],
            )
        )
    for deg, results in turns.items():
        rows.append((f"steady yaw rate, {deg:g} deg rudder (rad/s)", "", [f"{t[0]:.5f}" for t in results]))
    for deg in (15.0, 20.0):
        rows.append((f"speed in the steady {deg:g} deg turn (m/s)", "", [f"{t[1]:.4f}" for t in turns[deg]]))
    rows += [
        (
            "drift, 0.3 m/s current along +y, 60 s, start moving with the water: (dx, dy) (m)",
            "(0, 18)",
            ["({:.3f}, {:.3f})".format(*drift(m, (0.0, 0.3))) for m in models],
        ),
        (
            "drift as above, start with zero sway over ground: (dx, dy) (m)",
            "",
            ["({:.3f}, {:.3f})".format(*drift(m, (0.0, 0.3), moving_with_water=False)) for m in models],
        ),
        (
            "RK4 5 x 0.1 s vs 100 substeps, 60 s bang-bang rudder: max position gap (mm)",
            "< 1",
            [f"{1000 * rk4_error(m):.4f}" for m in models],
        ),
        (
            "rudder after 0.1 s of a step command (% of command)",
            "63",
            [f"{100 * rudder_fraction(m):.1f}" for m in models],
        ),
    ]
    lines = [
        "| quantity | SPEC §2 | " + " | ".join(f"`{m.name}`" for m in models) + " |",
        "| --- | --- | " + " | ".join("---" for _ in models) + " |",
    ]
    lines += [f"| {label} | {expected} | " + " | ".join(values) + " |" for label, expected, values in rows]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the table (no options; ``--help`` describes the command)."""
    parser = argparse.ArgumentParser(prog="python -m auvbench.dynamics.behaviour", description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    print(behaviour_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
