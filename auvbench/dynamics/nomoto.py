"""First-order Nomoto model: a cheap stand-in for ``remus100`` (SPEC §2).

    x' = U cos psi + V_x,  y' = U sin psi + V_y,  psi' = r,  r' = (K delta - r) / T

Constant speed U through the water, the world-frame current added to the kinematics, the same
rudder saturation and first-order lag as ``remus100``. K and T are fitted to ``remus100``
by ``python -m auvbench.dynamics.fit_nomoto`` (see :data:`FITTED_K`).

The state's ``u, v`` are kept equal to the over-ground velocity in the body frame,
(U + u_c, v_c), so a :class:`VehicleState` means the same thing under both models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from auvbench.dynamics.state import VehicleState, wrap_angle

NAME = "nomoto"

# Fitted to remus100 (default parameters) by `python -m auvbench.dynamics.fit_nomoto`, which printed
#   fitted on 15, 20 deg rudder steps: K = 0.26130 1/s, T = 0.06002 s (rms yaw-rate error 0.00663 rad/s)
#   rudder_deg  r_remus100  r_nomoto  error_%  radius_remus100_m  radius_nomoto_m
#            5     0.03279   0.02280   -30.46              45.29            65.78
#           10     0.05461   0.04561   -16.49              26.77            32.89
#           15     0.07213   0.06841    -5.16              19.88            21.93
#           20     0.08666   0.09121     5.25              16.17            16.45
# T is this short because remus100's yaw rate overshoots (0.131 rad/s at 1 s, 0.087 steady, 20 deg):
# the sideslip that builds up adds a restoring cross-flow moment, and a first-order model cannot
# overshoot. With T < h / 2.78 (h = dt / substeps) RK4 would go unstable; 0.06 s is safe for h <= 0.16 s.
FITTED_K = 0.26130  # 1/s
FITTED_T = 0.06002  # s


@dataclass(frozen=True)
class NomotoParams:
    """Parameters of the Nomoto model."""

    gain: float = FITTED_K  # K, steady yaw rate per rudder angle, 1/s
    time_constant: float = FITTED_T  # T, yaw time constant, s
    cruise_speed: float = 1.5  # U, constant speed through the water, m/s (SPEC §2)
    delta_max: float = math.radians(20.0)  # rudder saturation, rad (as remus100)
    t_delta: float = 0.1  # rudder first-order lag time constant, s (as remus100)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"NomotoParams.{f.name} must be a finite number > 0, got {value!r}")

    def coefficients(self) -> tuple[float, float, float]:
        """(K, 1/T, U): the constants of the hot path."""
        return self.gain, 1.0 / self.time_constant, self.cruise_speed


DEFAULT_PARAMS = NomotoParams()
DEFAULT_COEFFICIENTS = DEFAULT_PARAMS.coefficients()


def step_kernel(
    x: float,
    y: float,
    psi: float,
    u: float,
    v: float,
    r: float,
    delta: float,
    command: float,
    current_x: float,
    current_y: float,
    dt: float,
    substeps: int,
    delta_max: float,
    t_delta: float,
    c: tuple,
) -> tuple[float, float, float, float, float, float, float]:
    """One control step of ``dt`` s in ``substeps`` RK4 substeps (rudder handled as in remus100).

    The incoming ``u, v`` are ignored: speed through the water is the constant U.
    """
    if command != command:
        raise ValueError("rudder command is NaN")
    gain, inv_t, speed = c
    d_c = min(max(command, -delta_max), delta_max)
    h = dt / substeps
    half_h = 0.5 * h
    sixth_h = h / 6.0
    lag_half = math.exp(-half_h / t_delta)
    lag_full = lag_half * lag_half
    for _ in range(substeps):
        d_mid = d_c + (delta - d_c) * lag_half
        d_end = d_c + (delta - d_c) * lag_full
        # Stage derivatives: x' = U cos psi + V_x, y' = U sin psi + V_y, psi' = r, r' = (K delta - r)/T.
        k1p = r
        k1r = (gain * delta - r) * inv_t
        psi2 = psi + half_h * k1p
        k2p = r + half_h * k1r
        k2r = (gain * d_mid - k2p) * inv_t
        psi3 = psi + half_h * k2p
        k3p = r + half_h * k2r
        k3r = (gain * d_mid - k3p) * inv_t
        psi4 = psi + h * k3p
        k4p = r + h * k3r
        k4r = (gain * d_end - k4p) * inv_t
        x += (
            sixth_h * speed * (math.cos(psi) + 2.0 * (math.cos(psi2) + math.cos(psi3)) + math.cos(psi4)) + h * current_x
        )
        y += (
            sixth_h * speed * (math.sin(psi) + 2.0 * (math.sin(psi2) + math.sin(psi3)) + math.sin(psi4)) + h * current_y
        )
        psi += sixth_h * (k1p + 2.0 * (k2p + k3p) + k4p)
        r += sixth_h * (k1r + 2.0 * (k2r + k3r) + k4r)
        delta = d_end
    cos_psi = math.cos(psi)
    sin_psi = math.sin(psi)
    u = speed + current_x * cos_psi + current_y * sin_psi
    v = -current_x * sin_psi + current_y * cos_psi
    return x, y, wrap_angle(psi), u, v, r, delta


def step(
    state: VehicleState,
    rudder_command_rad: float,
    current_xy: tuple[float, float] = (0.0, 0.0),
    dt: float = 0.5,
    substeps: int = 5,
    params: NomotoParams = DEFAULT_PARAMS,
) -> VehicleState:
    """Advance ``state`` by ``dt`` s under a held rudder command (rad) and a world-frame current (m/s)."""
    c = DEFAULT_COEFFICIENTS if params is DEFAULT_PARAMS else params.coefficients()
    return VehicleState._make(
        step_kernel(
            *state,
            rudder_command_rad,
            current_xy[0],
            current_xy[1],
            dt,
            substeps,
            params.delta_max,
            params.t_delta,
            c,
        )
    )
