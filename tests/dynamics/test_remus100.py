"""The remus100 model against SPEC §2: parameters, steady speed, turning, sign convention, current."""

import itertools
import math

import numpy as np
import pytest

from auvbench.dynamics import Remus100Params, VehicleModel, VehicleState, get_model, remus100
from auvbench.dynamics.behaviour import drift, run, steady_speed, steady_turn
from auvbench.dynamics.remus100 import crossflow_integrals, derivatives

MODEL = get_model("remus100")
P = Remus100Params()


def test_derived_parameters_match_spec():
    k1, k2, k_prime = P.lamb_k_factors
    assert P.mass == pytest.approx(31.03, abs=0.005)
    assert P.inertia_z == pytest.approx(4.03, abs=0.005)
    assert (k1, k2, k_prime) == pytest.approx((0.0270, 0.9487, 0.8506), abs=5e-5)
    assert P.added_mass == pytest.approx((0.84, 29.44, 3.43), abs=0.005)
    assert P.mass_matrix == pytest.approx((31.87, 60.47, 7.45), abs=0.005)
    assert P.cd0 == pytest.approx(0.056, abs=0.0005)
    assert P.delta_max == pytest.approx(math.radians(20.0))


def test_thrust_balances_the_drag_at_cruise_speed():
    # At cruise, straight and in still water, the surge acceleration vanishes by construction.
    c = P.coefficients()
    _, _, _, u_dot, v_dot, r_dot = derivatives(0.0, P.cruise_speed, 0.0, 0.0, 0.0, 0.0, 0.0, c)
    assert (u_dot, v_dot, r_dot) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert P.thrust == pytest.approx(13.77, abs=0.005)


def test_thrust_follows_the_cruise_speed_parameter():
    faster = get_model("remus100", Remus100Params(cruise_speed=2.0))
    assert steady_speed(faster) == pytest.approx(2.0, abs=1e-6)


def test_steady_speed_with_zero_rudder():
    assert steady_speed(MODEL) == pytest.approx(1.5, abs=0.05)


@pytest.mark.parametrize(("v_r", "r"), [(0.3, 0.0), (-0.2, 0.1), (0.05, -0.2), (0.0, 0.3), (-0.01, 0.5), (0.1, 0.125)])
def test_crossflow_closed_form_matches_quadrature(v_r, r):
    h = P.length / 2.0
    x = np.linspace(-h, h, 200_001)
    w = v_r + x * r
    i_y, i_n = crossflow_integrals(v_r, r, h, h**3)
    assert i_y == pytest.approx(np.trapezoid(w * np.abs(w), x), rel=1e-8, abs=1e-12)
    assert i_n == pytest.approx(np.trapezoid(x * w * np.abs(w), x), rel=1e-8, abs=1e-12)


def test_crossflow_branches_meet_where_the_flow_sign_change_reaches_the_hull_ends():
    h = P.length / 2.0
    r = 0.2
    inside = crossflow_integrals(r * h * (1 - 1e-12), r, h, h**3)
    outside = crossflow_integrals(r * h, r, h, h**3)
    assert inside == pytest.approx(outside, rel=1e-9)


# SPEC §2 says "about 17 m" and "about 21 m": 15 % is loose on purpose (it still catches a wrong sign,
# a missing term or a factor of 2 in any force). What separates this model from Fossen's 6-DOF figures
# is measured, and held much tighter, by the tests after this one.
@pytest.mark.parametrize(("rudder_deg", "expected_radius"), [(20.0, 17.0), (15.0, 21.0)])
def test_steady_turning_radius(rudder_deg, expected_radius):
    radius = steady_turn(MODEL, rudder_deg)[2]
    assert radius == pytest.approx(expected_radius, rel=0.15)
    # The circle drawn on the ground has the same radius as speed / yaw rate.
    commands = [math.radians(rudder_deg)] * 400
    states = run(MODEL, MODEL.initial_state(), commands)[200:]
    xs = np.array([s.x for s in states])
    ys = np.array([s.y for s in states])
    # Algebraic circle fit: x^2 + y^2 = 2 a x + 2 b y + c.
    a, b, c = np.linalg.lstsq(np.stack([2 * xs, 2 * ys, np.ones_like(xs)], axis=1), xs**2 + ys**2, rcond=None)[0]
    assert math.sqrt(c + a * a + b * b) == pytest.approx(radius, rel=1e-3)


# Fossen's 6-DOF REMUS 100 (Python Vehicle Simulator, vehicles/remus100.py, current code) in steady
# turns, as reported for his current code (quoted, not re-run here): rudder deg -> (turning radius m, speed m/s).
FOSSEN_6DOF_TURNS = {15.0: (20.91, 1.474), 20.0: (16.99, 1.459)}

# This model's steady turns (300 s from straight cruise) when these tests were written, rudder deg ->
# (radius m, speed m/s). Any change to the default dynamics moves them: update docs/dynamics.md with them.
OUR_TURNS = {15.0: (19.875318, 1.4335566), 20.0: (16.168679, 1.4011797)}


@pytest.mark.parametrize("rudder_deg", sorted(FOSSEN_6DOF_TURNS))
def test_steady_turn_against_fossen_6dof(rudder_deg):
    """Radius within 6 % and speed within 5 % of Fossen's 6-DOF figures.

    Measured: radius -4.95 % (15 deg) and -4.83 % (20 deg), speed -2.74 % and -3.96 %. The radius gap is
    the cross-flow quadrature: Fossen sums 21 strips of L/20 where this model integrates exactly, and
    that alone makes the radius 6.5-6.7 % larger; his current code also drops the added-mass parts of
    the surge/sway Coriolis terms that this model keeps (about -1 % on the radius). With both, this
    3-DOF reduction is within 0.6 % of his radius (test_steady_turn_variants). Of the speed gap, the kept
    added-mass Coriolis term X += m k2 v_r r (v_r r < 0 in a turn) costs 1.3-1.7 %; the other 1.4-2.2 %
    is not separated here from what the reduction drops, and is likely this model's constant thrust
    against his fixed-rpm propeller.
    """
    _, speed, radius = steady_turn(MODEL, rudder_deg)
    fossen_radius, fossen_speed = FOSSEN_6DOF_TURNS[rudder_deg]
    assert radius == pytest.approx(fossen_radius, rel=0.06)
    assert speed == pytest.approx(fossen_speed, rel=0.05)
    assert radius < fossen_radius and speed < fossen_speed  # the known direction of both gaps


@pytest.mark.parametrize("rudder_deg", sorted(OUR_TURNS))
def test_steady_turn_is_pinned(rudder_deg):
    _, speed, radius = steady_turn(MODEL, rudder_deg)
    assert (radius, speed) == pytest.approx(OUR_TURNS[rudder_deg], rel=1e-6)


def _strip_sum_crossflow(v_r, r, half_length, half_length_cubed):
    """Fossen's cross-flow quadrature: 21 points x_i = -L/2 + i L/20, each weighted L/20, both ends in full."""
    dx = half_length / 10.0
    i_y = i_n = 0.0
    for i in range(21):
        x = -half_length + i * dx
        w = v_r + x * r
        i_y += w * abs(w) * dx
        i_n += x * w * abs(w) * dx
    return i_y, i_n


def test_strip_sum_overweights_the_hull_ends():
    # Straight sideslip: the 21 strips see 21 L/20 = 1.05 L of hull. Sideslip with yaw and the flow
    # one-signed along the hull: I_N = 2 v_r r int x^2 dx, and the strips sum x^2 as
    # (L/20)^3 sum k^2 (k = -10..10) = 770/8000 L^3 against L^3/12, 15.5 % too much yaw damping.
    h = P.length / 2.0
    strips_y = _strip_sum_crossflow(0.1, 0.0, h, h**3)[0]
    assert strips_y == pytest.approx(1.05 * crossflow_integrals(0.1, 0.0, h, h**3)[0], rel=1e-12)
    strips_n = _strip_sum_crossflow(0.1, 0.05, h, h**3)[1]
    assert strips_n == pytest.approx(770 / 8000 * 12 * crossflow_integrals(0.1, 0.05, h, h**3)[1], rel=1e-12)


# Test-side variants of the equations, each one of Fossen's choices that this model does not make:
# name -> (21-strip cross-flow sum, rigid-body-only surge/sway Coriolis, yaw damping faded with speed),
# and the measured steady turns (radius 15 deg, radius 20 deg, speed 15 deg, speed 20 deg), m and m/s.
# docs/dynamics.md ("Fidelity against Fossen's model") quotes this table.
TURN_VARIANTS = {
    "auvbench": ((False, False, False), (19.8753, 16.1687, 1.43356, 1.40118)),
    "strip sum": ((True, False, False), (21.1634, 17.2469, 1.43736, 1.40616)),
    "rigid-body Coriolis": ((False, True, False), (19.7044, 16.0132, 1.45185, 1.42482)),
    "Fossen current": ((True, True, False), (20.9926, 17.0930, 1.45389, 1.42752)),
    "faded yaw damping": ((False, False, True), (14.0854, 11.6953, 1.41309, 1.37729)),
    "Fossen before 2024-02": ((True, False, True), (15.3702, 12.7703, 1.42055, 1.38651)),
}


@pytest.mark.parametrize("name", list(TURN_VARIANTS))
def test_steady_turn_variants(name, monkeypatch):
    (strips, rigid_body_coriolis, fade_yaw), expected = TURN_VARIANTS[name]
    params = Remus100Params(fade_yaw_damping=fade_yaw)
    c = params.coefficients()
    if rigid_body_coriolis:
        # Fossen zeroes the added-mass entries CA(1,6), CA(2,6): X += m v_r r, Y -= m u_r r remain.
        c = c._replace(m11=params.mass, m22=params.mass)
    if strips:
        monkeypatch.setattr(remus100, "crossflow_integrals", _strip_sum_crossflow)
    model = VehicleModel("remus100", params, remus100.step_kernel, c)
    turns = {deg: steady_turn(model, deg) for deg in (15.0, 20.0)}
    measured = (turns[15.0][2], turns[20.0][2], turns[15.0][1], turns[20.0][1])
    assert measured == pytest.approx(expected, rel=2e-5)
    if name == "Fossen current":
        # Both of Fossen's current choices in these 3-DOF equations: within 1 % (measured +0.40 %, +0.61 %)
        # of his 6-DOF radius, so roll, pitch, heave and his propeller together move the radius by < 1 %.
        for deg, (fossen_radius, _) in FOSSEN_6DOF_TURNS.items():
            assert turns[deg][2] == pytest.approx(fossen_radius, rel=0.01)


def test_tighter_rudder_turns_tighter():
    radii = [steady_turn(MODEL, deg)[2] for deg in (5.0, 10.0, 15.0, 20.0)]
    assert radii == sorted(radii, reverse=True)


def test_positive_rudder_turns_to_starboard():
    states = run(MODEL, MODEL.initial_state(), [math.radians(10.0)] * 10)
    assert all(s.r > 0 for s in states)
    assert all(later.psi > earlier.psi for earlier, later in itertools.pairwise(states))
    assert states[-1].y > 0  # starboard of the start line


def test_port_and_starboard_turns_mirror_each_other():
    commands = [0.3, 0.1, -0.2, 0.35, 0.0] * 8
    starboard = run(MODEL, MODEL.initial_state(), commands)
    port = run(MODEL, MODEL.initial_state(), [-c for c in commands])
    for s, p in zip(starboard, port, strict=True):
        assert (p.x, p.y, p.psi, p.u, p.v, p.r, p.delta) == pytest.approx(
            (s.x, -s.y, -s.psi, s.u, -s.v, -s.r, -s.delta), abs=1e-12
        )


@pytest.mark.parametrize("current_xy", [(0.0, 0.3), (0.3, 0.0), (-0.2, -0.2)])
def test_current_drifts_a_vehicle_moving_with_the_water_by_current_times_time(current_xy):
    dx, dy = drift(MODEL, current_xy, duration=60.0)
    assert (dx, dy) == pytest.approx((60.0 * current_xy[0], 60.0 * current_xy[1]), abs=1e-6)


def test_cross_current_drags_a_vehicle_with_zero_sway_along_up_to_its_speed():
    dx, dy = drift(MODEL, (0.0, 0.3), duration=60.0, moving_with_water=False)
    # Quadratic cross-flow drag brings v_r from -0.3 m/s toward 0 as 0.3 / (1 + k 0.3 t), which
    # loses ln(1 + 0.3 k t) / k of drift, k = 1/2 rho D C_d2D L / M22 ~ 3.1 1/m: about 1.3 m in 60 s.
    k = 0.5 * P.rho * P.diameter * P.cd_crossflow * P.length / P.mass_matrix[1]
    assert dy == pytest.approx(18.0 - math.log(1.0 + 0.3 * k * 60.0) / k, abs=0.05)
    assert abs(dx) < 0.1


def test_current_only_shifts_the_motion_through_the_water():
    # A constant irrotational current moves the whole water-relative motion along with it, turns
    # included: this checks the body-frame current derivative nu_c' = (r v_c, -r u_c).
    current = (0.25, -0.15)
    rng = np.random.default_rng(3)
    commands = list(rng.uniform(-0.4, 0.4, 120))
    still = run(MODEL, MODEL.initial_state(), commands)
    moving = run(MODEL, MODEL.initial_state(current_xy=current), commands, current)
    for k, (s, m) in enumerate(zip(still, moving, strict=True)):
        t = 0.5 * (k + 1)
        assert (m.x, m.y, m.psi, m.r) == pytest.approx(
            (s.x + current[0] * t, s.y + current[1] * t, s.psi, s.r), abs=1e-6
        )


@pytest.mark.parametrize("current_xy", [(0.0, 0.0), (0.3, -0.2)])
def test_no_blow_up_over_10000_random_rudder_steps(current_xy):
    rng = np.random.default_rng(0)
    state = MODEL.initial_state()
    max_speed = max_rate = 0.0
    for command in rng.uniform(-1.0, 1.0, 10_000) * MODEL.delta_max:
        state = MODEL.step(state, float(command), current_xy)
        max_speed = max(max_speed, math.hypot(state.u, state.v))
        max_rate = max(max_rate, abs(state.r))
    assert all(math.isfinite(value) for value in state)
    assert -math.pi <= state.psi < math.pi
    assert max_speed < 1.5 + math.hypot(*current_xy) + 0.1
    assert max_rate < 0.2


def test_rudder_saturates_at_delta_max():
    for command in (1.0, 100.0, math.inf):
        states = run(MODEL, MODEL.initial_state(), [command] * 4)
        assert max(s.delta for s in states) <= MODEL.delta_max
        assert states[-1].delta == pytest.approx(MODEL.delta_max, rel=1e-3)
    assert MODEL.step(MODEL.initial_state(), -math.inf).delta < 0


def test_nan_rudder_command_raises():
    with pytest.raises(ValueError, match="NaN"):
        MODEL.step(MODEL.initial_state(), math.nan)


def test_starting_from_rest_is_fine():
    state = MODEL.step(VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.2)
    assert all(math.isfinite(value) for value in state)


@pytest.mark.parametrize(("field", "value"), [("length", -1.0), ("t_yaw", 0.0), ("rudder_area", math.nan)])
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"{field}.*{value}"):
        Remus100Params(**{field: value})
