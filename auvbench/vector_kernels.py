"""The step's events, reward and observation as one loop over sub-envs, for numba (docs/speed.md): the batched
env runs it over its rows, the single env over its one row (:mod:`auvbench.fast_step`).

:func:`post_step` and :func:`move_obstacles` are plain Python over arrays and ``math`` so that ``numba.njit``
compiles them (through :func:`auvbench.accel.vector_kernel_functions`); without numba they run as they are. They do
per sub-env what ``World._events``, ``reward.reward_terms``, the ``et``/``oracle`` observations (SPEC §3-§4,
Eq. 1-16) and the scripted obstacle motion of ``world.py`` do, calling the same equation functions
(:data:`EQUATIONS`, compiled with the loop). Compiled for the single env they compute distances with CPython's
``hypot`` (:mod:`auvbench.exact_hypot`) and return the plain-Python floats; for the batched env with the C
library's, which is faster and differs in the last bit of about 0.6% of distances. Those reference modules are
the spec; ``tests/test_fast_step.py`` checks the single env's step against them byte for byte, and
``tests/test_vector_env.py`` the batched env against the single env on every id (to 1e-9: the batched env's
vectorised dynamics differ from the scalar kernel by about 1e-14).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from auvbench.dynamics.models import cruise_state
from auvbench.exact_hypot import hypot
from auvbench.perception import (  # noqa: F401 - TWO_PI: wrap_angle's global
    REACH_MARGIN,
    TWO_PI,
    desired_heading,
    normalised_bearing,
    normalised_distance,
    triggered_bearing,
    triggered_distance,
    wrap_angle,
)
from auvbench.reward import obstacle_gain, obstacle_reward, progress_reward, target_reward

prange = range
"""The loops over sub-envs of :func:`post_step`, :func:`move_obstacles` and :func:`remus100_substep`: ``range`` as
plain Python and in the serial compilation, ``numba.prange`` where :mod:`auvbench.accel` compiles them for threads
(``parallel=True``); each sub-env is computed alone, so any thread count gives the same floats."""

EQUATIONS = (
    "cruise_state",
    "wrap_angle",
    "desired_heading",
    "triggered_distance",
    "triggered_bearing",
    "normalised_distance",
    "normalised_bearing",
    "target_reward",
    "obstacle_gain",
    "obstacle_reward",
    "progress_reward",
)
"""The equation functions of :mod:`auvbench.perception`, :mod:`auvbench.reward` and the vehicle models' initial state
(:func:`auvbench.dynamics.models.cruise_state`) the loops call: numba compiles them with the loops
(:func:`auvbench.accel.vector_kernel_functions`), so each equation has one definition."""

_PI = math.pi


def clip(value: float) -> float:
    return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value


class StepArrays(NamedTuple):
    """:func:`post_step`'s arguments by name, in its order (built by keyword, passed as ``post_step(*arrays)``;
    ``tests/test_vector_env.py`` checks the fields against the signature). N sub-envs, K obstacle slots."""

    rows: np.ndarray  # indices of the sub-envs to update
    vehicle: np.ndarray  # (N, 7) state after the step
    positions: np.ndarray  # (N, K, 2) obstacle centres, m
    mask: np.ndarray  # (N, K) real obstacle slots
    radius: np.ndarray  # (N, K) phi_o, m
    collision_radius: np.ndarray  # (N, K) m
    unsafe_radius: np.ndarray  # (N, K) m
    target: np.ndarray  # (N, 2) m
    target_radius: np.ndarray  # (N,) m
    arena: np.ndarray  # (N, 4) x_min, x_max, y_min, y_max
    target_scale: np.ndarray  # (N,) Eq. 10's denominator, m
    spans: np.ndarray  # (N, 2) arena extents, m
    scale: np.ndarray  # (N,) slot distance scale: sensor range (et) or arena diagonal (oracle), m
    sensor_range: np.ndarray  # (N,) rho_max, m
    noise: np.ndarray  # (N, K, 2) range and bearing noise already scaled by their std (not read if none)
    range_noisy: np.ndarray  # (N,) range noise on
    bearing_noisy: np.ndarray  # (N,) bearing noise on
    coefficients: np.ndarray  # reward.COEFFICIENT_NAMES: k_t, k_o1, eff. k_o2, unsafe, collision, oob, success, k_p
    charge_once: bool  # unsafe_penalty_mode == "once"
    oracle: bool  # oracle observation (every obstacle visible) instead of et
    in_unsafe: np.ndarray  # (N, K) in: E_r of the last step; out: this step's
    target_distance: np.ndarray  # (N,) in: rho_t of the last step; out: this step's (the progress term's approach)
    min_distances: np.ndarray  # (N, K) running minimum, updated (set +inf first to start it)
    distances: np.ndarray  # (N, K) out: centre distances (NaN in padded slots)
    detected: np.ndarray  # (N, K) out: E_d with the true distance (Eq. 5)
    flags: np.ndarray  # (N, 5) out: collision, out_of_bounds, success (inside the target circle), entered unsafe,
    # inside an unsafe zone (info's "unsafe")
    terms: np.ndarray  # (7, N) out: reward.TERM_NAMES (target, obstacle, unsafe, collision, ..., progress)
    rewards: np.ndarray  # (N,) out: the sum of the terms (Eq. 16)
    observations: np.ndarray  # (N, 4 + 2 slots) float32 out
    keys: np.ndarray  # (N, K, 2) scratch: each sub-env's (distance, bearing) slot keys


def post_step(
    rows: np.ndarray,
    vehicle: np.ndarray,
    positions: np.ndarray,
    mask: np.ndarray,
    radius: np.ndarray,
    collision_radius: np.ndarray,
    unsafe_radius: np.ndarray,
    target: np.ndarray,
    target_radius: np.ndarray,
    arena: np.ndarray,
    target_scale: np.ndarray,
    spans: np.ndarray,
    scale: np.ndarray,
    sensor_range: np.ndarray,
    noise: np.ndarray,
    range_noisy: np.ndarray,
    bearing_noisy: np.ndarray,
    coefficients: np.ndarray,
    charge_once: bool,
    oracle: bool,
    in_unsafe: np.ndarray,
    target_distance: np.ndarray,
    min_distances: np.ndarray,
    distances: np.ndarray,
    detected: np.ndarray,
    flags: np.ndarray,
    terms: np.ndarray,
    rewards: np.ndarray,
    observations: np.ndarray,
    keys: np.ndarray,
) -> None:
    """Events, reward terms and observation of the sub-envs ``rows``: the arrays of :class:`StepArrays`."""
    n_slots = mask.shape[1]
    slots = (observations.shape[1] - 4) // 2
    k_t, k_o1, k_o2 = coefficients[0], coefficients[1], coefficients[2]
    for r in prange(rows.shape[0]):
        i = rows[r]
        x = vehicle[i, 0]
        y = vehicle[i, 1]
        psi = vehicle[i, 2]
        cos_psi = math.cos(psi)
        sin_psi = math.sin(psi)
        entered = False
        inside = False
        collision = False
        nearest = -1
        nearest_surface = 0.0
        bearing_of = -1  # the slot whose true bearing (Eq. 3, before noise) `bearing` holds
        bearing = 0.0
        count = 0
        for j in range(n_slots):
            if not mask[i, j]:
                distances[i, j] = np.nan
                min_distances[i, j] = np.nan
                detected[i, j] = False
                in_unsafe[i, j] = False
                continue
            px = positions[i, j, 0]
            py = positions[i, j, 1]
            d = hypot(px - x, py - y)  # World._events
            distances[i, j] = d
            unsafe = d <= unsafe_radius[i, j]
            if unsafe and not in_unsafe[i, j]:
                entered = True
            inside = inside or unsafe
            in_unsafe[i, j] = unsafe
            if d <= collision_radius[i, j]:
                collision = True
            if d < min_distances[i, j]:
                min_distances[i, j] = d
            detected[i, j] = d <= radius[i, j] + sensor_range[i]
            if detected[i, j]:
                surface = d - radius[i, j]
                if nearest < 0 or surface < nearest_surface:
                    nearest = j
                    nearest_surface = surface
            # Measured distance (Eq. 1-2, body frame) and bearing (Eq. 3) with the sensor noise, for the observation,
            # as the single env computes them; the body-frame distance equals d up to rounding, so an obstacle beyond
            # its reach by more than REACH_MARGIN plus the size of its range noise (drawn already) cannot fill a
            # slot and is skipped.
            reach = radius[i, j] + sensor_range[i] + REACH_MARGIN
            if range_noisy[i]:
                reach += abs(noise[i, j, 0])
            if not (oracle or d <= reach):
                continue
            dx = px - x
            dy = py - y
            x_r = cos_psi * dx + sin_psi * dy
            y_r = -sin_psi * dx + cos_psi * dy
            rho = hypot(x_r, y_r)
            if range_noisy[i]:
                rho = max(0.0, rho + noise[i, j, 0])
            if oracle or rho <= radius[i, j] + sensor_range[i]:  # Eq. 5 on the measured distance
                alpha = math.atan2(y_r, x_r)
                if j == nearest:  # kept for the obstacle term, which reads the nearest one's true bearing
                    bearing_of = j
                    bearing = alpha
                if bearing_noisy[i]:
                    alpha = wrap_angle(alpha + noise[i, j, 1])
                keys[i, count, 0] = triggered_distance(1.0, rho, radius[i, j], sensor_range[i]) / scale[i]  # Eq. 6, 8
                keys[i, count, 1] = triggered_bearing(1.0, alpha) / _PI  # Eq. 7, 9 (E_d = 1)
                count += 1
        out_of_bounds = not (arena[i, 0] <= x <= arena[i, 1] and arena[i, 2] <= y <= arena[i, 3])
        tx = target[i, 0]
        ty = target[i, 1]
        rho_t = hypot(tx - x, ty - y)
        success = rho_t <= target_radius[i]
        approach = target_distance[i] - rho_t  # meaningless at a reset, where no term is paid
        target_distance[i] = rho_t
        flags[i, 0] = collision
        flags[i, 1] = out_of_bounds
        flags[i, 2] = success
        flags[i, 3] = entered
        flags[i, 4] = inside
        # Reward (reward.reward_terms): Eq. 11, 13-15 and the progress term, one line each; Eq. 16 sums them.
        desired = desired_heading(x, y, tx, ty)
        r_t = target_reward(k_t, rho_t / target_scale[i], psi, desired)
        r_o = 0.0
        if nearest >= 0:
            alpha = bearing
            if bearing_of != nearest:  # its measured distance was beyond its reach: not computed in the loop
                dx = positions[i, nearest, 0] - x
                dy = positions[i, nearest, 1] - y
                alpha = math.atan2(-sin_psi * dx + cos_psi * dy, cos_psi * dx + sin_psi * dy)
            k_o = obstacle_gain(k_o1, k_o2, 1.0 if in_unsafe[i, nearest] else 0.0)
            r_o = obstacle_reward(k_o, normalised_distance(nearest_surface, sensor_range[i]), normalised_bearing(alpha))
        charged = entered if charge_once else inside
        r_u = coefficients[3] if charged else 0.0
        r_c = coefficients[4] if collision else 0.0
        r_b = coefficients[5] if out_of_bounds else 0.0
        r_s = coefficients[6] if success and not collision else 0.0
        r_p = progress_reward(coefficients[7], approach)
        terms[0, i] = r_t
        terms[1, i] = r_o
        terms[2, i] = r_u
        terms[3, i] = r_c
        terms[4, i] = r_b
        terms[5, i] = r_s
        terms[6, i] = r_p
        rewards[i] = r_t + r_o + r_u + r_c + r_b + r_s + r_p
        # Observation: header (Eq. 4), then the nearest slots sorted by (distance, bearing).
        observations[i, 0] = psi / _PI
        observations[i, 1] = desired / _PI
        observations[i, 2] = clip((tx - x) / spans[i, 0])
        observations[i, 3] = clip((ty - y) / spans[i, 1])
        for s in range(slots):
            best = -1
            for c in range(count):
                if keys[i, c, 0] == np.inf:
                    continue
                if best < 0 or keys[i, c, 0] < keys[i, best, 0]:
                    best = c
                elif keys[i, c, 0] == keys[i, best, 0] and keys[i, c, 1] < keys[i, best, 1]:
                    best = c  # sorting (distance, bearing) pairs breaks distance ties by bearing
            if best < 0:
                observations[i, 4 + 2 * s] = 1.0
                observations[i, 5 + 2 * s] = 1.0
            else:
                observations[i, 4 + 2 * s] = clip(keys[i, best, 0])
                observations[i, 5 + 2 * s] = clip(keys[i, best, 1])
                keys[i, best, 0] = np.inf


def move_obstacles(
    positions: np.ndarray,  # (N, K, 2) m, updated
    velocities: np.ndarray,  # (N, K, 2) m/s, updated
    moving: np.ndarray,  # (N, K)
    first_moving: np.ndarray,  # (N,) each sub-env's first moving slot (K if none): the slots before it are skipped
    end_a: np.ndarray,  # (N, K, 2) m
    unit: np.ndarray,  # (N, K, 2) unit vector from end a to end b
    length: np.ndarray,  # (N, K) segment length, m
    speed: np.ndarray,  # (N, K) m/s
    dt: float,
    end_tolerance: float,
) -> None:
    """``world.scripted_obstacle_velocity`` and ``World.move_obstacles`` for every moving obstacle."""
    n_envs, n_slots = moving.shape
    for i in prange(n_envs):
        for j in range(first_moving[i], n_slots):
            if not moving[i, j]:
                continue
            px = positions[i, j, 0]
            py = positions[i, j, 1]
            ax = end_a[i, j, 0]
            ay = end_a[i, j, 1]
            ux = unit[i, j, 0]
            uy = unit[i, j, 1]
            along = (px - ax) * ux + (py - ay) * uy
            if along >= length[i, j] - end_tolerance:
                direction = -1.0
            elif along <= end_tolerance:
                direction = 1.0
            else:
                direction = 1.0 if velocities[i, j, 0] * ux + velocities[i, j, 1] * uy > 0.0 else -1.0
            travelled = min(max(along + direction * speed[i, j] * dt, 0.0), length[i, j])
            vx = (ax + travelled * ux - px) / dt
            vy = (ay + travelled * uy - py) / dt
            velocities[i, j, 0] = vx
            velocities[i, j, 1] = vy
            positions[i, j, 0] = px + vx * dt
            positions[i, j, 1] = py + vy * dt


def generator_at(generators: Sequence[np.random.Generator], i: int) -> np.random.Generator:
    """``generators[i]``; compiled, numba's typed ``List.getitem_unchecked`` (:func:`auvbench.accel.
    vector_kernel_functions`; ``i`` is always a sub-env's index), which skips the bounds check and the status test
    of the checked index: 6-16 µs less per batch step of 1024 noisy sub-envs (docs/speed.md)."""
    return generators[i]


def sensor_noise(
    rows: np.ndarray,  # (R,) the sub-envs whose noise is drawn
    items: np.ndarray,  # (R,) measured items per row (obstacles, or sonar rays)
    range_std: np.ndarray,  # (N,) m
    bearing_std: np.ndarray,  # (N,) rad; zero for no bearing noise
    generators: Sequence[np.random.Generator],  # (N,) each sub-env's generator (a numba typed List when compiled)
    out: np.ndarray,  # (N, >= max items, 2) out: range and bearing noise of item j of sub-env rows[r] (zero past
    # its items); the other sub-envs' rows are left as they are
) -> None:
    """Sensor noise in the single env's order (``observations.measured_obstacles``): per item its range, then its
    bearing, each ``std * generator.standard_normal()``, drawn only where the std is positive. Compiled, numba draws
    numpy's own normals from the generator and advances its state in place (``benchmarks/noise_draws.py`` checks
    the values), so a sub-env's stream is the single env's draw for draw."""
    for r in prange(rows.shape[0]):  # each sub-env draws from its own generator: any thread count, the same values
        i = rows[r]
        generator = generator_at(generators, i)
        for j in range(out.shape[1]):
            range_noise = 0.0
            bearing_noise = 0.0
            if j < items[r]:
                if range_std[i] > 0.0:
                    range_noise = range_std[i] * generator.standard_normal()
                if bearing_std[i] > 0.0:
                    bearing_noise = bearing_std[i] * generator.standard_normal()
            out[i, j, 0] = range_noise
            out[i, j, 1] = bearing_noise


def put_barrier_layouts(
    indices: np.ndarray,  # (R,) the sub-envs reset
    obstacles: np.ndarray,  # (R, K, 10) barrier_layouts.OBSTACLE_COLUMNS, from barrier_layouts.draw_arrays
    scalars: np.ndarray,  # (R, 9) barrier_layouts.SCALAR_COLUMNS
    collision_margin: float,  # m
    unsafe_margin: float,  # m
    rudder_failure_factor: float,
    cruise_speed: float,  # m/s
    far: float,  # the position of an empty slot, m
    mask: np.ndarray,  # (N, K) out, and every array below: the batched env's per-layout fields
    radius: np.ndarray,
    collision_radius: np.ndarray,
    unsafe_radius: np.ndarray,
    moving: np.ndarray,
    end_a: np.ndarray,
    unit: np.ndarray,
    length: np.ndarray,
    speed: np.ndarray,
    target: np.ndarray,
    failure_step: np.ndarray,
    failure_stuck: np.ndarray,
    failure_factor: np.ndarray,
    current: np.ndarray,
    vehicle: np.ndarray,  # (N, 7) out: the initial state (models.cruise_state)
    positions: np.ndarray,  # (N, K, 2) out
    velocities: np.ndarray,  # (N, K, 2) out: world.initial_obstacle_velocity
) -> None:
    """The per-layout fields of the sub-envs ``indices`` from their barrier layouts' kernel arrays, with the
    floats the batched env's table rows of those layouts' specs hold (``vector_env._layout_arrays``; tested)."""
    n_slots = mask.shape[1]
    for row in range(indices.shape[0]):
        i = indices[row]
        count = int(scalars[row, 8])
        for j in range(n_slots):
            real = j < count
            is_moving = real and obstacles[row, j, 3] == 1.0
            r = obstacles[row, j, 2]
            ax, ay = obstacles[row, j, 4], obstacles[row, j, 5]
            dx, dy = obstacles[row, j, 6] - ax, obstacles[row, j, 7] - ay
            segment = np.hypot(dx, dy) if is_moving else 1.0  # the C library's hypot, compiled or not
            mask[i, j] = real
            radius[i, j] = r if real else 1.0
            collision_radius[i, j] = r + collision_margin if real else -1.0
            unsafe_radius[i, j] = r + unsafe_margin if real else -1.0
            moving[i, j] = is_moving
            end_a[i, j, 0] = ax if is_moving else 0.0
            end_a[i, j, 1] = ay if is_moving else 0.0
            unit[i, j, 0] = dx / segment if is_moving else 0.0
            unit[i, j, 1] = dy / segment if is_moving else 0.0
            length[i, j] = segment
            speed[i, j] = obstacles[row, j, 8] if is_moving else 0.0
            sign = 1.0 if obstacles[row, j, 9] == 1.0 else -1.0  # toward end b, else toward end a
            scale = sign * obstacles[row, j, 8] / segment if is_moving else 0.0
            velocities[i, j, 0] = dx * scale if is_moving else 0.0
            velocities[i, j, 1] = dy * scale if is_moving else 0.0
            positions[i, j, 0] = obstacles[row, j, 0] if real else far
            positions[i, j, 1] = obstacles[row, j, 1] if real else far
        target[i, 0] = scalars[row, 3]
        target[i, 1] = scalars[row, 4]
        failed = scalars[row, 7] >= 0.0
        failure_step[i] = scalars[row, 7] if failed else np.inf
        failure_stuck[i] = False
        failure_factor[i] = rudder_failure_factor if failed else 1.0
        current_x = scalars[row, 5] * math.cos(scalars[row, 6])  # spec.Current.velocity
        current_y = scalars[row, 5] * math.sin(scalars[row, 6])
        current[i, 0] = current_x
        current[i, 1] = current_y
        state = cruise_state(scalars[row, 0], scalars[row, 1], scalars[row, 2], current_x, current_y, cruise_speed)
        for c in range(7):
            vehicle[i, c] = state[c]


# remus100 RK4 over the batch, shaped for SIMD ------------------------------------------------------------------
# The compiled scalar kernel spends about 0.7 µs per env-step in 20 derivative evaluations, latency-bound on
# libm's exp, sin and cos. :func:`remus100_substep` runs one RK4 substep over the whole batch held in one
# (STATE_ROWS, N) array with only arithmetic inside (exp by argument scaling and squaring, the stage headings by
# rotating (cos psi, sin psi) through the small angle h r, both with Taylor polynomials), which LLVM vectorises.
# It agrees with the scalar kernel to about 1e-14; rows that leave the polynomials' ranges are flagged (row 12)
# and stepped again with the scalar kernel by the caller.

STATE_ROWS = 13  # x, y, psi, u, v, r, delta, cos psi, sin psi, saturated command, current x, current y, flag
MAX_SPEED_SQ = 4.0  # (m/s)^2 over ground beyond which a row is flagged (keeps k U_r <= 8 for exp_neg)
MAX_CURRENT_SQ = 0.25  # (m/s)^2
MAX_ROTATION = 0.5  # rad per stage within which the rotation polynomials are exact to 1e-16


def exp_neg(x: float) -> float:
    """``exp(-x)`` for 0 <= x <= 8 as ``exp(-x / 32) ** 32``, Taylor to degree 13 (about 1e-15 relative)."""
    y = -x * (1.0 / 32.0)
    p = 1.0 / 6227020800.0
    p = p * y + 1.0 / 479001600.0
    p = p * y + 1.0 / 39916800.0
    p = p * y + 1.0 / 3628800.0
    p = p * y + 1.0 / 362880.0
    p = p * y + 1.0 / 40320.0
    p = p * y + 1.0 / 5040.0
    p = p * y + 1.0 / 720.0
    p = p * y + 1.0 / 120.0
    p = p * y + 1.0 / 24.0
    p = p * y + 1.0 / 6.0
    p = p * y + 0.5
    p = p * y + 1.0
    p = p * y + 1.0
    p = p * p
    p = p * p
    p = p * p
    p = p * p
    return p * p


def rotate(cos_a: float, sin_a: float, d: float) -> tuple[float, float]:
    """``(cos(a + d), sin(a + d))`` from ``cos a`` and ``sin a``, for |d| <= 0.5 (Taylor to d^15 and d^14)."""
    d2 = d * d
    s = -1.0 / 1307674368000.0
    s = s * d2 + 1.0 / 6227020800.0
    s = s * d2 - 1.0 / 39916800.0
    s = s * d2 + 1.0 / 362880.0
    s = s * d2 - 1.0 / 5040.0
    s = s * d2 + 1.0 / 120.0
    s = s * d2 - 1.0 / 6.0
    s = (s * d2 + 1.0) * d
    c = -1.0 / 87178291200.0
    c = c * d2 + 1.0 / 479001600.0
    c = c * d2 - 1.0 / 3628800.0
    c = c * d2 + 1.0 / 40320.0
    c = c * d2 - 1.0 / 720.0
    c = c * d2 + 1.0 / 24.0
    c = c * d2 - 0.5
    c = c * d2 + 1.0
    return cos_a * c - sin_a * s, sin_a * c + cos_a * s


def remus100_derivatives(
    cos_psi: float, sin_psi: float, u: float, v: float, r: float, delta: float, current_x: float, current_y: float,
    c: tuple,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """``remus100.derivatives`` (x', y', u', v', r'; psi' = r) without branches or libm calls but sqrt."""
    (
        inv_m11, inv_m22, inv_m66, m11, m22, thrust, hull_drag, rudder_lift, rudder_x, crossflow, h, h3, d11, d22,
        d66, damping_decay, fade_yaw,
    ) = c  # fmt: skip
    u_c = current_x * cos_psi + current_y * sin_psi
    v_c = -current_x * sin_psi + current_y * cos_psi
    u_r = u - u_c
    v_r = v - v_c
    speed_sq = u_r * u_r + v_r * v_r
    fade = exp_neg(damping_decay * math.sqrt(speed_sq))
    # remus100.crossflow_integrals with both branches computed and one selected.
    one_sign = abs(v_r) >= abs(r) * h
    sign_v = -1.0 if v_r < 0.0 else 1.0
    inv_r = 1.0 / (1.0 if one_sign else r)
    a = v_r + r * h
    b = v_r - r * h
    f_diff = (a * a * abs(a) - b * b * abs(b)) / 3.0
    g_diff = (a * a * a * abs(a) - b * b * b * abs(b)) / 4.0
    i_y = sign_v * (2.0 * h * v_r * v_r + (2.0 / 3.0) * h3 * r * r) if one_sign else f_diff * inv_r
    i_n = sign_v * ((4.0 / 3.0) * h3 * v_r * r) if one_sign else (g_diff - v_r * f_diff) * inv_r * inv_r
    rudder_y = -rudder_lift * speed_sq * delta
    signed_speed_sq = speed_sq if u_r >= 0.0 else -speed_sq  # copysign(speed_sq, u_r)
    surge = (
        thrust
        - hull_drag * signed_speed_sq
        - rudder_lift * speed_sq * delta * delta
        - d11 * fade * u_r
        + m22 * v_r * r
    )
    sway = rudder_y - crossflow * i_y - d22 * fade * v_r - m11 * u_r * r
    yaw = rudder_x * rudder_y - crossflow * i_n - d66 * (1.0 + fade_yaw * (fade - 1.0)) * r
    return (
        u * cos_psi - v * sin_psi,
        u * sin_psi + v * cos_psi,
        surge * inv_m11 + r * v_c,
        sway * inv_m22 - r * u_c,
        yaw * inv_m66,
    )


def remus100_substep(state: np.ndarray, n: int, h: float, lag_half: float, lag_full: float, c: tuple) -> None:
    """One RK4 substep of ``remus100.step_kernel`` for the ``n`` columns of ``state`` (rows: ``STATE_ROWS``)."""
    half_h = 0.5 * h
    sixth_h = h / 6.0
    for i in prange(n):
        u = state[3, i]
        v = state[4, i]
        r = state[5, i]
        delta = state[6, i]
        cos_psi = state[7, i]
        sin_psi = state[8, i]
        d_c = state[9, i]
        cx = state[10, i]
        cy = state[11, i]
        d_mid = d_c + (delta - d_c) * lag_half
        d_end = d_c + (delta - d_c) * lag_full
        k1x, k1y, k1u, k1v, k1r = remus100_derivatives(cos_psi, sin_psi, u, v, r, delta, cx, cy, c)
        k1p = r
        c2, s2 = rotate(cos_psi, sin_psi, half_h * k1p)
        k2p = r + half_h * k1r
        k2x, k2y, k2u, k2v, k2r = remus100_derivatives(
            c2, s2, u + half_h * k1u, v + half_h * k1v, k2p, d_mid, cx, cy, c
        )
        c3, s3 = rotate(cos_psi, sin_psi, half_h * k2p)
        k3p = r + half_h * k2r
        k3x, k3y, k3u, k3v, k3r = remus100_derivatives(
            c3, s3, u + half_h * k2u, v + half_h * k2v, k3p, d_mid, cx, cy, c
        )
        c4, s4 = rotate(cos_psi, sin_psi, h * k3p)
        k4p = r + h * k3r
        k4x, k4y, k4u, k4v, k4r = remus100_derivatives(c4, s4, u + h * k3u, v + h * k3v, k4p, d_end, cx, cy, c)
        turn = sixth_h * (k1p + 2.0 * (k2p + k3p) + k4p)
        cos_next, sin_next = rotate(cos_psi, sin_psi, turn)
        outside = (
            (abs(half_h * k2p) > MAX_ROTATION)
            | (abs(h * k3p) > MAX_ROTATION)
            | (abs(turn) > MAX_ROTATION)
            | (u * u + v * v > MAX_SPEED_SQ)
            | (cx * cx + cy * cy > MAX_CURRENT_SQ)
        )
        state[12, i] = state[12, i] + (1.0 if outside else 0.0)
        state[0, i] = state[0, i] + sixth_h * (k1x + 2.0 * (k2x + k3x) + k4x)
        state[1, i] = state[1, i] + sixth_h * (k1y + 2.0 * (k2y + k3y) + k4y)
        state[2, i] = state[2, i] + turn
        state[3, i] = u + sixth_h * (k1u + 2.0 * (k2u + k3u) + k4u)
        state[4, i] = v + sixth_h * (k1v + 2.0 * (k2v + k3v) + k4v)
        state[5, i] = r + sixth_h * (k1r + 2.0 * (k2r + k3r) + k4r)
        state[6, i] = d_end
        state[7, i] = cos_next
        state[8, i] = sin_next
