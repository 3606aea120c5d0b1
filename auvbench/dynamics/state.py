"""The vehicle state shared by every dynamics model, and heading wrapping (SPEC §1)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

_PI = math.pi
_TWO_PI = 2.0 * math.pi


class VehicleState(NamedTuple):
    """Planar vehicle state.

    ``u`` and ``v`` are the velocity over ground expressed in the body frame (not the velocity
    through the water), so the kinematics of SPEC §1 apply to them directly.
    """

    x: float  # world position, m (x from start toward target)
    y: float  # world position, m (y to starboard of that line)
    psi: float  # heading, rad, from +x toward +y, wrapped to [-pi, pi)
    u: float  # surge velocity over ground, body frame, m/s
    v: float  # sway velocity over ground, body frame (starboard positive), m/s
    r: float  # yaw rate, rad/s (positive turns to starboard)
    delta: float  # actual rudder angle, rad (positive turns to starboard)


STATE_FIELDS: tuple[str, ...] = VehicleState._fields


def wrap_angle(angle: float) -> float:
    """Wrap an angle in rad to [-pi, pi)."""
    wrapped = (angle + _PI) % _TWO_PI - _PI
    # Rounding in the modulo can land exactly on +pi for inputs just below an odd multiple of -pi.
    if wrapped >= _PI:
        wrapped -= _TWO_PI
    return wrapped


def wrap_angle_array(angle: np.ndarray) -> np.ndarray:
    """Element-wise :func:`wrap_angle` for arrays (same arithmetic, same results)."""
    wrapped = np.mod(angle + _PI, _TWO_PI) - _PI
    return np.where(wrapped >= _PI, wrapped - _TWO_PI, wrapped)
