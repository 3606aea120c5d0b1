"""Eq. 1-9 and Eq. 12 against hand-computed cases."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvbench import perception as pc


def test_relative_position_identity_heading():
    """Eq. 1 with psi = 0 is a plain shift."""
    assert pc.relative_position(3.0, 4.0, 0.0, 0.0, 0.0) == pytest.approx((3.0, 4.0))


def test_relative_position_rotated():
    """Facing +y (psi = pi/2): a point on +y is dead ahead, a point on +x is 5 m to port (y_r < 0)."""
    assert pc.relative_position(0.0, 5.0, 0.0, 0.0, math.pi / 2) == pytest.approx((5.0, 0.0), abs=1e-12)
    assert pc.relative_position(5.0, 0.0, 0.0, 0.0, math.pi / 2) == pytest.approx((0.0, -5.0), abs=1e-12)


def test_relative_position_shifted_and_rotated():
    """Vehicle at (1, 1) heading 45 deg; the point (2, 2) is sqrt(2) m dead ahead."""
    assert pc.relative_position(2.0, 2.0, 1.0, 1.0, math.pi / 4) == pytest.approx((math.sqrt(2.0), 0.0), abs=1e-12)


def test_distance_and_bearing():
    """Eq. 2 and Eq. 3 on the 3-4-5 triangle."""
    assert pc.relative_distance(3.0, 4.0) == pytest.approx(5.0)
    assert pc.relative_bearing(3.0, 4.0) == pytest.approx(math.atan2(4.0, 3.0))
    assert pc.relative_bearing(-1.0, 0.0) == pytest.approx(math.pi)


def test_desired_heading():
    """Eq. 4: the full-range arctan toward the target."""
    assert pc.desired_heading(0.0, 0.0, 95.0, 0.0) == 0.0
    assert pc.desired_heading(0.0, 0.0, 0.0, 10.0) == pytest.approx(math.pi / 2)
    assert pc.desired_heading(10.0, 0.0, 0.0, 0.0) == pytest.approx(math.pi)


def test_detection_flag_boundary():
    """Eq. 5 with the paper's numbers: detection circle 1.5 + 4.5 = 6 m, inclusive."""
    assert pc.detection_flag(6.0, 1.5, 4.5) == 1.0
    assert pc.detection_flag(6.01, 1.5, 4.5) == 0.0


def test_triggered_distance_and_bearing():
    """Eq. 6-7: surface distance when detected, rho_max and pi when not."""
    assert pc.triggered_distance(1.0, 5.0, 1.5, 4.5) == pytest.approx(3.5)
    assert pc.triggered_distance(0.0, 50.0, 1.5, 4.5) == pytest.approx(4.5)
    assert pc.triggered_bearing(1.0, 0.3) == pytest.approx(0.3)
    assert pc.triggered_bearing(0.0, 0.3) == pytest.approx(math.pi)


def test_normalisation():
    """Eq. 8-9."""
    assert pc.normalised_distance(3.5, 4.5) == pytest.approx(3.5 / 4.5)
    assert pc.normalised_bearing(math.pi / 2) == pytest.approx(0.5)


def test_unsafe_flag_boundary():
    """Eq. 12: unsafe circle 1.5 + 2.5 = 4 m from the centre, inclusive."""
    assert pc.unsafe_flag(4.0, 4.0) == 1.0
    assert pc.unsafe_flag(4.01, 4.0) == 0.0


@pytest.mark.parametrize("angle", [-7.0, -math.pi, -1.0, 0.0, 1.0, math.pi, 7.0, 100.0])
def test_wrap_angle_range(angle):
    wrapped = pc.wrap_angle(angle)
    assert -math.pi <= wrapped < math.pi
    assert math.isclose(math.cos(wrapped), math.cos(angle), abs_tol=1e-9)
    assert math.isclose(math.sin(wrapped), math.sin(angle), abs_tol=1e-9)


def _wrap_by_modulo(angle: float) -> float:
    """The formula :func:`auvbench.perception.wrap_angle` states, by Python's float modulo."""
    return (angle + math.pi) % pc.TWO_PI - math.pi


_WRAP_EDGES = [
    0.0, -0.0, math.pi, -math.pi, pc.TWO_PI, -pc.TWO_PI, 3 * math.pi, -3 * math.pi, 5 * math.pi, -5 * math.pi,
    *(math.nextafter(edge, toward) for edge in (math.pi, -math.pi, 3 * math.pi, -3 * math.pi)
      for toward in (-math.inf, math.inf)),
    1e-300, -1e-300, 5e-324, -5e-324, 1e300, -1e300, math.inf, -math.inf, math.nan,
]  # fmt: skip


def _same_float(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1.0, a) == math.copysign(1.0, b))


@pytest.mark.parametrize("angle", _WRAP_EDGES)
def test_wrap_angle_is_its_modulo_formula_at_the_edges(angle):
    """The branches that skip ``fmod`` give the modulo's float, its sign of zero included."""
    assert _same_float(pc.wrap_angle(angle), _wrap_by_modulo(angle))


@settings(max_examples=3000, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True) | st.floats(-20.0, 20.0))
def test_wrap_angle_is_its_modulo_formula(angle):
    assert _same_float(pc.wrap_angle(angle), _wrap_by_modulo(angle))


def test_compiled_wrap_angle_is_its_modulo_formula():
    """Compiled by numba (as the step and layout kernels call it), the same floats as Python's modulo."""
    numba = pytest.importorskip("numba")
    compiled = numba.njit(pc.wrap_angle)
    rng = np.random.default_rng(0)
    angles = [*_WRAP_EDGES, *rng.uniform(-20.0, 20.0, 20_000), *rng.uniform(-1e6, 1e6, 2_000)]
    for angle in angles:
        assert _same_float(compiled(angle), _wrap_by_modulo(angle)), angle
