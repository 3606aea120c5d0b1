"""Environment perception model of the paper (Section 3.1-3.2.1, Eq. 1-9).

Each function implements one equation on plain floats (scalar ``math``: these sit in the step's hot path).
Frames follow SPEC §1: world x toward the target, y to starboard, heading psi from +x toward +y.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
REACH_MARGIN = 1e-6
"""m. The measured distance ``hypot(x_r, y_r)`` (Eq. 2) equals the centre distance ``hypot(dx, dy)`` up to a few
ulps (about 1e-14 m at 100 m): without range noise, an obstacle farther than its reach by more than this is
measured beyond it too, so the steps skip its bearing and slot."""


def wrap_angle(angle: float) -> float:
    """Wrap an angle in rad to [-pi, pi): ``(angle + pi) % 2 pi - pi``.

    Where ``v = angle + pi`` lies in [-2 pi, 4 pi) the remainder is computed without the C library's ``fmod``, to
    the same float: ``v`` itself in [0, 2 pi), ``v - 2 pi`` in [2 pi, 4 pi) (exact, by Sterbenz's lemma, as
    ``fmod`` is) and ``v + 2 pi`` in (-2 pi, 0), Python's sign rule (``tests/test_perception.py`` compares both).
    The compiled loops call it per step, and per simulated step of a layout's straight path, where skipping
    ``fmod`` took about a fifth off the layout kernel (docs/speed.md)."""
    shifted = angle + math.pi
    if 0.0 <= shifted < TWO_PI:
        remainder = shifted + 0.0  # -0.0 % 2 pi is +0.0
    elif TWO_PI <= shifted < 2.0 * TWO_PI:
        remainder = shifted - TWO_PI
    elif -TWO_PI < shifted < 0.0:
        remainder = shifted + TWO_PI
    else:
        remainder = shifted % TWO_PI
    return remainder - math.pi


def relative_position(px: float, py: float, x: float, y: float, psi: float) -> tuple[float, float]:
    """Eq. 1: ``[x_r, y_r] = T(psi) (p - pos)`` with ``T(psi) = [[cos, sin], [-sin, cos]]``.

    Returns the world point ``p`` in the body frame of a vehicle at ``(x, y)`` with heading ``psi``
    (x_r forward, y_r to starboard), in m.
    """
    dx = px - x
    dy = py - y
    c = math.cos(psi)
    s = math.sin(psi)
    return c * dx + s * dy, -s * dx + c * dy


def relative_distance(x_r: float, y_r: float) -> float:
    """Eq. 2: ``rho = sqrt(x_r^2 + y_r^2)`` in m."""
    return math.hypot(x_r, y_r)


def relative_bearing(x_r: float, y_r: float) -> float:
    """Eq. 3: ``alpha = atan2(y_r, x_r)`` in [-pi, pi]; 0 is dead ahead, positive to starboard."""
    return math.atan2(y_r, x_r)


def desired_heading(x: float, y: float, x_h: float, y_h: float) -> float:
    """Eq. 4: ``oh = atan2(y_h - y, x_h - x)``, the heading toward the target (the paper's arctan, full range)."""
    return math.atan2(y_h - y, x_h - x)


def detection_flag(rho: float, obstacle_radius: float, sensor_range: float) -> float:
    """Eq. 5: ``E_d = 1`` if ``rho <= phi_o + rho_max`` else 0 (rho is the centre distance)."""
    return 1.0 if rho <= obstacle_radius + sensor_range else 0.0


def triggered_distance(e_d: float, rho: float, obstacle_radius: float, sensor_range: float) -> float:
    """Eq. 6: ``rho_o = E_d (rho - phi_o) + (1 - E_d) rho_max`` (distance from the obstacle surface, m)."""
    return e_d * (rho - obstacle_radius) + (1.0 - e_d) * sensor_range


def triggered_bearing(e_d: float, alpha: float) -> float:
    """Eq. 7: ``alpha_o = E_d alpha + (1 - E_d) pi`` (an undetected obstacle reads as dead astern)."""
    return e_d * alpha + (1.0 - e_d) * math.pi


def normalised_distance(rho_o: float, sensor_range: float) -> float:
    """Eq. 8: ``rho_bar_o = rho_o / rho_max``."""
    return rho_o / sensor_range


def normalised_bearing(alpha_o: float) -> float:
    """Eq. 9: ``alpha_bar_o = alpha_o / pi``."""
    return alpha_o / math.pi


def unsafe_flag(rho: float, unsafe_radius: float) -> float:
    """Eq. 12: ``E_r = 1`` if the centre distance ``rho <= R_unsafe`` (= phi_o + rho_e) else 0."""
    return 1.0 if rho <= unsafe_radius else 0.0
