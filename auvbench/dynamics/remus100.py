"""REMUS 100 horizontal-plane 3-DOF model (surge, sway, yaw), SPEC §2.

A reduction of Fossen's REMUS 100 model (Handbook of Marine Craft Hydrodynamics and Motion
Control, 2nd ed. 2021, §8.4.2, and the numbers of his public Python Vehicle Simulator) to the
horizontal plane. Equations of motion in the relative velocity nu_r = nu - nu_c:

    M nu_r' = tau_prop + tau_hull + tau_rudder + tau_crossflow - C(nu_r) nu_r - D(U_r) nu_r
    nu'     = nu_r' + nu_c'      with nu_c' = (r v_c, -r u_c) for a constant world-frame current

The second line is exact, not an approximation: for a constant, irrotational current the
body-frame current rotates with the vehicle, and since the rigid-body Coriolis term depends only
on r its nu_c part cancels M_RB nu_c' exactly (Fossen 2021, on modelling a constant irrotational
current), so writing every hydrodynamic and inertial term in nu_r is the full model.

The hot path (:func:`derivatives`, :func:`step_kernel`) is plain scalar float maths over floats
and tuples so numba's ``@njit`` can compile it unchanged; a batch is stepped row by row with it
(``VehicleModel.step_batch``, ``auvbench.accel``), so it is the one definition of the model's RK4 step besides the
batched env's vectorised kernel (``auvbench.vector_kernels.remus100_substep``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

from auvbench.dynamics.state import VehicleState, wrap_angle

NAME = "remus100"


@dataclass(frozen=True)
class Remus100Params:
    """Physical inputs of the model; everything else is derived from them (see properties)."""

    length: float = 1.6  # L, hull length, m (Fossen)
    diameter: float = 0.19  # D, hull diameter, m (Fossen)
    rho: float = 1026.0  # water density, kg/m^3 (Fossen)
    cd_frontal: float = 0.42  # hull drag coefficient on the frontal area pi b^2, - (Allen et al. 2000)
    wetted_area_factor: float = 0.7  # S = factor * L * D, - (Fossen: 70 % of the L x D rectangle)
    cd_crossflow: float = 1.198  # C_d2D, 2-D cross-flow drag coefficient, - (Hoerner's curve at B/2T = 0.5)
    t_surge: float = 20.0  # linear-damping time constant in surge, s (Fossen)
    t_sway: float = 20.0  # linear-damping time constant in sway, s (Fossen)
    t_yaw: float = 1.0  # linear-damping time constant in yaw, s (Fossen)
    damping_decay: float = 3.0  # k in the exp(-k U_r) fade-out of linear damping, s/m (Fossen)
    # Interpretation: Fossen's current simulator fades only surge and sway damping with speed
    # (an older version also faded yaw); True reproduces the older variant.
    fade_yaw_damping: bool = False
    rudder_area: float = 0.0133  # A_r, m^2 (Fossen: 2 x 0.00665 m^2 fin area)
    rudder_lift_slope: float = 0.5  # C_L_delta, 1/rad (Fossen)
    rudder_x: float = -0.8  # x_r, rudder position aft of the origin, m (Fossen: -L/2)
    cruise_speed: float = 1.5  # surge speed with zero rudder that sets the constant thrust, m/s (SPEC §2)
    delta_max: float = math.radians(20.0)  # rudder saturation, rad (SPEC §2 interpretation; MSS value)
    t_delta: float = 0.1  # rudder first-order lag time constant, s (Fossen)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("rudder_x", "fade_yaw_damping"):
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"Remus100Params.{f.name} must be a finite number > 0, got {value!r}")
        if not math.isfinite(self.rudder_x):
            raise ValueError(f"Remus100Params.rudder_x must be finite, got {self.rudder_x!r}")

    # Geometry and rigid body (prolate spheroid of semi-axes a = L/2, b = D/2).
    @property
    def semi_axes(self) -> tuple[float, float]:
        """(a, b), m."""
        return self.length / 2.0, self.diameter / 2.0

    @property
    def mass(self) -> float:
        """m = 4/3 pi rho a b^2, kg (neutrally buoyant spheroid)."""
        a, b = self.semi_axes
        return 4.0 / 3.0 * math.pi * self.rho * a * b * b

    @property
    def inertia_z(self) -> float:
        """I_z = m (a^2 + b^2) / 5, kg m^2."""
        a, b = self.semi_axes
        return self.mass * (a * a + b * b) / 5.0

    @property
    def lamb_k_factors(self) -> tuple[float, float, float]:
        """Lamb's k-factors (k1, k2, k') of the prolate spheroid (Fossen 2021, §8.4.2)."""
        a, b = self.semi_axes
        e = math.sqrt(1.0 - (b / a) ** 2)
        log_term = math.log((1.0 + e) / (1.0 - e))
        alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * log_term - e)
        beta0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e**3) * log_term
        k1 = alpha0 / (2.0 - alpha0)
        k2 = beta0 / (2.0 - beta0)
        k_prime = e**4 * (beta0 - alpha0) / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta0 - alpha0)))
        return k1, k2, k_prime

    @property
    def added_mass(self) -> tuple[float, float, float]:
        """(-X_udot, -Y_vdot, -N_rdot) = (m k1, m k2, k' I_z), kg, kg, kg m^2."""
        k1, k2, k_prime = self.lamb_k_factors
        return self.mass * k1, self.mass * k2, k_prime * self.inertia_z

    @property
    def mass_matrix(self) -> tuple[float, float, float]:
        """Diagonal of M = M_RB + M_A: (M11, M22, M66), kg, kg, kg m^2."""
        a11, a22, a66 = self.added_mass
        return self.mass + a11, self.mass + a22, self.inertia_z + a66

    @property
    def wetted_area(self) -> float:
        """S = 0.7 L D, m^2."""
        return self.wetted_area_factor * self.length * self.diameter

    @property
    def cd0(self) -> float:
        """C_D0 = C_d pi b^2 / S, the hull drag coefficient referred to S, -."""
        _, b = self.semi_axes
        return self.cd_frontal * math.pi * b * b / self.wetted_area

    @property
    def linear_damping(self) -> tuple[float, float, float]:
        """(D11, D22, D66) = M_ii / T_i before the speed fade-out, kg/s, kg/s, kg m^2/s."""
        m11, m22, m66 = self.mass_matrix
        return m11 / self.t_surge, m22 / self.t_sway, m66 / self.t_yaw

    @property
    def thrust(self) -> float:
        """Constant propeller thrust, N, that holds ``cruise_speed`` with zero rudder in still water.

        At u_r = U0, v_r = r = delta = 0 the only surge forces are hull drag and the faded linear
        damping, so X = 0 gives T = 1/2 rho S C_D0 U0^2 + D11 exp(-k U0) U0 (13.77 N at 1.5 m/s).
        """
        u0 = self.cruise_speed
        d11 = self.linear_damping[0]
        return 0.5 * self.rho * self.wetted_area * self.cd0 * u0 * u0 + d11 * math.exp(-self.damping_decay * u0) * u0

    def coefficients(self) -> Remus100Coefficients:
        """The derived constants of the hot path, packed once."""
        m11, m22, m66 = self.mass_matrix
        d11, d22, d66 = self.linear_damping
        half_length = self.length / 2.0
        return Remus100Coefficients(
            inv_m11=1.0 / m11,
            inv_m22=1.0 / m22,
            inv_m66=1.0 / m66,
            m11=m11,
            m22=m22,
            thrust=self.thrust,
            hull_drag=0.5 * self.rho * self.wetted_area * self.cd0,
            rudder_lift=0.5 * self.rho * self.rudder_area * self.rudder_lift_slope,
            rudder_x=self.rudder_x,
            crossflow=0.5 * self.rho * self.diameter * self.cd_crossflow,
            half_length=half_length,
            half_length_cubed=half_length**3,
            d11=d11,
            d22=d22,
            d66=d66,
            damping_decay=self.damping_decay,
            fade_yaw=1.0 if self.fade_yaw_damping else 0.0,
        )


class Remus100Coefficients(NamedTuple):
    """Constants of :func:`derivatives`, all floats (a plain tuple to numba)."""

    inv_m11: float  # 1/M11, 1/kg
    inv_m22: float  # 1/M22, 1/kg
    inv_m66: float  # 1/M66, 1/(kg m^2)
    m11: float  # M11 = m + m k1, kg (Coriolis Y -= M11 u_r r)
    m22: float  # M22 = m + m k2, kg (Coriolis X += M22 v_r r)
    thrust: float  # constant propeller thrust, N
    hull_drag: float  # 1/2 rho S C_D0, kg/m
    rudder_lift: float  # 1/2 rho A_r C_L_delta, kg/m per rad
    rudder_x: float  # x_r, m
    crossflow: float  # 1/2 rho D C_d2D, kg/m^2
    half_length: float  # L/2, m
    half_length_cubed: float  # (L/2)^3, m^3
    d11: float  # linear surge damping, kg/s
    d22: float  # linear sway damping, kg/s
    d66: float  # linear yaw damping, kg m^2/s
    damping_decay: float  # k of exp(-k U_r), s/m
    fade_yaw: float  # 1.0 if the yaw damping fades with speed, else 0.0


DEFAULT_PARAMS = Remus100Params()
DEFAULT_COEFFICIENTS = DEFAULT_PARAMS.coefficients()


def crossflow_integrals(v_r: float, r: float, half_length: float, half_length_cubed: float) -> tuple[float, float]:
    """Closed-form cross-flow integrals over the hull, x in [-L/2, L/2], w = v_r + x r.

    Returns (I_Y, I_N) = (int w|w| dx, int x w|w| dx); the forces are -1/2 rho D C_d2D times them.
    Where w keeps one sign along the hull (|v_r| >= |r| L/2) the integrand is +-w^2, a polynomial:
    I_Y = s (L v^2 + L^3 r^2 / 12), I_N = s L^3 v r / 6. Otherwise w changes sign inside the hull,
    r != 0, and the antiderivatives F(w) = w^2|w|/3, G(w) = w^3|w|/4 give
    I_Y = (F(a) - F(b)) / r and I_N = (G(a) - G(b) - v (F(a) - F(b))) / r^2, a, b = v +- r L/2,
    which cannot cancel catastrophically because a and b have opposite signs.
    """
    h = half_length
    if abs(v_r) >= abs(r) * h:
        i_y = 2.0 * h * v_r * v_r + (2.0 / 3.0) * half_length_cubed * r * r
        i_n = (4.0 / 3.0) * half_length_cubed * v_r * r
        if v_r < 0.0:
            return -i_y, -i_n
        return i_y, i_n
    a = v_r + r * h
    b = v_r - r * h
    f_diff = (a * a * abs(a) - b * b * abs(b)) / 3.0
    g_diff = (a * a * a * abs(a) - b * b * b * abs(b)) / 4.0
    return f_diff / r, (g_diff - v_r * f_diff) / (r * r)


def derivatives(
    psi: float, u: float, v: float, r: float, delta: float, current_x: float, current_y: float, c: tuple
) -> tuple[float, float, float, float, float, float]:
    """Time derivatives (x', y', psi', u', v', r') for the rudder angle ``delta`` (rad).

    ``u, v`` are over-ground body-frame velocities; ``current_x, current_y`` the constant world-frame
    current, m/s; ``c`` a :class:`Remus100Coefficients`.
    """
    (
        inv_m11,
        inv_m22,
        inv_m66,
        m11,
        m22,
        thrust,
        hull_drag,
        rudder_lift,
        rudder_x,
        crossflow,
        h,
        h3,
        d11,
        d22,
        d66,
        damping_decay,
        fade_yaw,
    ) = c
    cos_psi = math.cos(psi)
    sin_psi = math.sin(psi)
    u_c = current_x * cos_psi + current_y * sin_psi
    v_c = -current_x * sin_psi + current_y * cos_psi
    u_r = u - u_c
    v_r = v - v_c
    speed_sq = u_r * u_r + v_r * v_r
    fade = math.exp(-damping_decay * math.sqrt(speed_sq))

    i_y, i_n = crossflow_integrals(v_r, r, h, h3)

    rudder_y = -rudder_lift * speed_sq * delta
    surge = (
        thrust
        - hull_drag * math.copysign(speed_sq, u_r)
        - rudder_lift * speed_sq * delta * delta
        - d11 * fade * u_r
        + m22 * v_r * r
    )
    sway = rudder_y - crossflow * i_y - d22 * fade * v_r - m11 * u_r * r
    yaw = rudder_x * rudder_y - crossflow * i_n - d66 * (1.0 + fade_yaw * (fade - 1.0)) * r

    return (
        u * cos_psi - v * sin_psi,
        u * sin_psi + v * cos_psi,
        r,
        surge * inv_m11 + r * v_c,
        sway * inv_m22 - r * u_c,
        yaw * inv_m66,
    )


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
    """One control step of ``dt`` s in ``substeps`` RK4 substeps; returns the new state as a tuple.

    The rudder command is held for the step (zero-order hold) and saturated to +-delta_max, so the
    first-order lag has the exact solution delta(t) = d_c + (delta_0 - d_c) exp(-t / T_delta);
    the RK4 stages read it at t, t + h/2 and t + h rather than integrating it.
    """
    if command != command:
        raise ValueError("rudder command is NaN")
    d_c = min(max(command, -delta_max), delta_max)
    h = dt / substeps
    half_h = 0.5 * h
    sixth_h = h / 6.0
    lag_half = math.exp(-half_h / t_delta)
    lag_full = lag_half * lag_half
    for _ in range(substeps):
        d_mid = d_c + (delta - d_c) * lag_half
        d_end = d_c + (delta - d_c) * lag_full
        k1x, k1y, k1p, k1u, k1v, k1r = derivatives(psi, u, v, r, delta, current_x, current_y, c)
        k2x, k2y, k2p, k2u, k2v, k2r = derivatives(
            psi + half_h * k1p, u + half_h * k1u, v + half_h * k1v, r + half_h * k1r, d_mid, current_x, current_y, c
        )
        k3x, k3y, k3p, k3u, k3v, k3r = derivatives(
            psi + half_h * k2p, u + half_h * k2u, v + half_h * k2v, r + half_h * k2r, d_mid, current_x, current_y, c
        )
        k4x, k4y, k4p, k4u, k4v, k4r = derivatives(
            psi + h * k3p, u + h * k3u, v + h * k3v, r + h * k3r, d_end, current_x, current_y, c
        )
        x += sixth_h * (k1x + 2.0 * (k2x + k3x) + k4x)
        y += sixth_h * (k1y + 2.0 * (k2y + k3y) + k4y)
        psi += sixth_h * (k1p + 2.0 * (k2p + k3p) + k4p)
        u += sixth_h * (k1u + 2.0 * (k2u + k3u) + k4u)
        v += sixth_h * (k1v + 2.0 * (k2v + k3v) + k4v)
        r += sixth_h * (k1r + 2.0 * (k2r + k3r) + k4r)
        delta = d_end
    return x, y, wrap_angle(psi), u, v, r, delta


def step(
    state: VehicleState,
    rudder_command_rad: float,
    current_xy: tuple[float, float] = (0.0, 0.0),
    dt: float = 0.5,
    substeps: int = 5,
    params: Remus100Params = DEFAULT_PARAMS,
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
