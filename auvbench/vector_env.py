"""The native batched env: :class:`AUVVectorEnv`, arrays over the batch (SPEC §2-§5).

``gymnasium.make_vec("auvbench/RandomDynamic-v0", num_envs=1024)`` returns it (every id registers it as its
``vector_entry_point``). Sub-environment ``i`` is :class:`~auvbench.env.AUVEnv` with the same kwargs, and gives
the same trajectories to 1e-9 for the same seeds and actions (``tests/test_vector_env.py`` checks every id):

* Seeding as gymnasium's vector envs: ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (a list gives one seed
  per env); each sub-env has its own generator, used exactly as the single env uses its ``np_random`` (the
  random layout seed of a reset without seed, then the sensor noise), so noisy variants draw the same numbers.
* Random layouts come from each sub-env's layout seed (``options["layout_seed"]``, an int or one per env, else
  the reset seed, else a training seed drawn from its generator), like the single env.
* Autoreset: gymnasium 1.x's next-step mode (default): the step after an episode ends resets that sub-env
  (its action is ignored; reward 0, not terminated, not truncated, the reset's observation). ``autoreset_mode=
  "Disabled"`` leaves finished sub-envs running until ``reset(options={"reset_mask": mask})``.
* Compute: with numba (``auvbench[fast]``) the dynamics run compiled over the batch (``remus100`` vectorised,
  to about 1e-14 of the scalar kernel; ``nomoto`` the scalar kernel, the same floats; see
  :func:`auvbench.accel.batch_stepper`) and events, reward, obstacle motion and the et/oracle observation in
  compiled loops (:mod:`auvbench.vector_kernels`); without numba (or for the sonar), numpy over ``(num_envs,
  max_obstacles)`` arrays and the model's numpy ``step_batch``. Layouts with fewer obstacles are padded with
  masked slots.
* ``info`` holds arrays: ``is_success``, ``collision``, ``out_of_bounds``, ``unsafe``, ``layout_seed``,
  ``position`` ``(num_envs, 2)``, ``heading``, ``obstacle_distances`` ``(num_envs, max_obstacles)`` (NaN in padded
  slots) and the ``reward_terms`` by name, every step; ``min_distance`` and ``min_clearance`` (NaN in padded
  slots) with their ``_min_distance`` mask where an episode ended. The single env's other per-obstacle arrays
  are the attributes :attr:`obstacle_positions`, :attr:`detected` and :attr:`in_unsafe_zone`. With
  ``info_format="arrays"`` the info has the single env's keys of that format (:mod:`auvbench.array_info`), each
  with a batch axis, in every step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from auvbench.accel import batch_stepper, compiled_vector_kernels
from auvbench.array_info import REWARD_PREFIX
from auvbench.dynamics import VehicleModel
from auvbench.env import AUVEnv
from auvbench.metrics import EpisodeRecord
from auvbench.observations import EventTriggeredObservation, OracleObservation, SonarObservation, blind_out
from auvbench.reward import TERM_NAMES
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, ScenarioSpec
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig, draw_arrays
from auvbench.world import END_TOLERANCE, initial_obstacle_velocity

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_FAR = 1.0e6  # m: where padded obstacle slots sit (they are masked out everywhere as well)

# Per-layout constants and initial state, one row per sub-env (shapes without the batch axis).
_STATIC_FIELDS = (
    "mask", "radius", "collision_radius", "unsafe_radius", "detection_radius", "moving", "end_a", "unit",
    "length", "speed", "target", "target_radius", "arena", "target_scale", "spans", "diagonal", "sensor_range",
    "current", "range_std", "bearing_std", "failure_step", "failure_stuck", "failure_factor",
)  # fmt: skip


def _wrap(angle: np.ndarray) -> np.ndarray:
    """:func:`auvbench.perception.wrap_angle` over arrays (numpy's float remainder is Python's)."""
    return np.remainder(angle + _PI, _TWO_PI) - _PI


def _clip(value: np.ndarray) -> np.ndarray:
    return np.minimum(np.maximum(value, -1.0), 1.0)


@lru_cache(maxsize=2 * (len(TRAIN_SEEDS) + len(TEST_SEEDS)))
def _layout_arrays(layout: ScenarioSpec, k: int, model: VehicleModel) -> dict[str, np.ndarray]:
    """The per-layout fields of :class:`AUVVectorEnv` for ``k`` obstacle slots, with their packed ``_float`` and
    ``_bool`` table rows. Cached per process like the layouts themselves (specs are frozen and hashable)."""
    obstacles = layout.obstacles
    pad = k - len(obstacles)
    arena = layout.arena
    failure = layout.perturbations.rudder_failure
    current = layout.perturbations.current.velocity()
    x, y, psi = layout.start

    def padded(values: list, fill: Any) -> np.ndarray:
        return np.asarray(list(values) + [fill] * pad, dtype=float)

    motions = [o.motion for o in obstacles]
    lengths = [m.length if m is not None else 1.0 for m in motions]
    units = [
        ((m.end_b[0] - m.end_a[0]) / length, (m.end_b[1] - m.end_a[1]) / length) if m is not None else (0.0, 0.0)
        for m, length in zip(motions, lengths)
    ]
    row = {
        "mask": np.arange(k) < len(obstacles),
        "radius": padded([o.radius for o in obstacles], 1.0),
        "collision_radius": padded([layout.collision_radius(o) for o in obstacles], -1.0),
        "unsafe_radius": padded([layout.unsafe_radius(o) for o in obstacles], -1.0),
        "detection_radius": padded([o.radius + layout.sensor_range for o in obstacles], -1.0),
        "moving": np.asarray([m is not None for m in motions] + [False] * pad),
        "end_a": padded([m.end_a if m is not None else (0.0, 0.0) for m in motions], (0.0, 0.0)),
        "unit": padded(units, (0.0, 0.0)),
        "length": padded(lengths, 1.0),
        "speed": padded([m.speed if m is not None else 0.0 for m in motions], 0.0),
        "target": np.asarray(layout.target),
        "target_radius": np.asarray(layout.target_radius),
        "arena": np.asarray((arena.x_min, arena.x_max, arena.y_min, arena.y_max)),
        "target_scale": np.asarray(math.hypot(arena.abs_x_max, arena.abs_y_max) - layout.target_radius),
        "spans": np.asarray((arena.x_max - arena.x_min, arena.y_max - arena.y_min)),
        "diagonal": np.asarray(math.hypot(arena.x_max - arena.x_min, arena.y_max - arena.y_min)),
        "sensor_range": np.asarray(layout.sensor_range),
        "current": np.asarray(current),
        "range_std": np.asarray(layout.perturbations.range_noise_std),
        "bearing_std": np.asarray(layout.perturbations.bearing_noise_std),
        "failure_step": np.asarray(np.inf if failure is None else float(failure.step)),
        "failure_stuck": np.asarray(failure is not None and failure.kind == "stuck"),
        "failure_factor": np.asarray(1.0 if failure is None else failure.factor),
        "vehicle": np.asarray(model.initial_state(x, y, psi, current_xy=current)),
        "positions": padded([o.position for o in obstacles], (_FAR, _FAR)),
        "velocities": padded([initial_obstacle_velocity(o) for o in obstacles], (0.0, 0.0)),
    }
    row["_float"] = np.concatenate([row[name].ravel() for name in _STATIC_FIELDS if row[name].dtype != bool])
    row["_bool"] = np.concatenate([row[name].ravel() for name in _STATIC_FIELDS if row[name].dtype == bool])
    for array in row.values():
        array.flags.writeable = False
    return row


class AUVVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`~auvbench.env.AUVEnv` stepped together with numpy (see the module doc).

    Args:
        num_envs: number of sub-environments.
        scenario: a registered scenario name (or :class:`~auvbench.scenarios.Scenario`).
        max_episode_steps: truncation limit (the registration's, passed by ``make_vec``); default the layout's.
        autoreset_mode: ``"NextStep"`` (default) or ``"Disabled"`` (a :class:`gymnasium.vector.AutoresetMode`).
        **kwargs: the :class:`~auvbench.env.AUVEnv` kwargs (dynamics, observation, reward, perturbations...).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        num_envs: int,
        scenario: Any = "SingleObstacle",
        *,
        max_episode_steps: int | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError("AUVVectorEnv does not render; use gymnasium.make_vec(..., vectorization_mode='sync')")
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED):
            raise ValueError(f"autoreset_mode must be NextStep or Disabled, got {mode.value!r}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.template = AUVEnv(scenario, **kwargs)  # parses and validates the kwargs exactly as the single env
        self.scenario = self.template.scenario
        self.model = self.template.model
        self.reward_config = self.template.reward_config
        self.observation_type = self.template.observation_type
        self.num_envs = num_envs
        self.render_mode = None
        self.single_observation_space = self.template.observation_space
        self.single_action_space = self.template.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        first = self.template.layout
        self.dt, self.substeps = first.dt, first.substeps
        self.max_episode_steps = first.max_episode_steps if max_episode_steps is None else int(max_episode_steps)
        self.slots = self.scenario.random.n_obstacles[1] if self.scenario.randomised else len(first.obstacles)
        self.action_delay = first.perturbations.action_delay
        self._step_dynamics = batch_stepper(self.model)
        self._rows: dict[int, dict[str, np.ndarray]] = {}
        # Barrier layouts (the v1 random scenarios) are drawn straight into the tables, many at once; env kwargs
        # that replace layout values take the spec path.
        self._draws_barriers = isinstance(self.scenario.random, BarrierLayoutConfig) and not self.template._overrides
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        n, k = num_envs, self.slots
        self.layout_seed = np.zeros(n, dtype=np.int64)
        # Every per-layout constant lives in one float table and one bool table (a reset is one row copy each);
        # self._static holds named views of their columns.
        row = self._row(first)
        # The fields every barrier layout of this scenario shares, taken once from the first layout's row.
        self._shared_fields = {
            name: row[name] for name in ("target_radius", "arena", "target_scale", "spans", "diagonal", "sensor_range")
        }
        self._float_fields = [name for name in _STATIC_FIELDS if row[name].dtype != bool]
        self._bool_fields = [name for name in _STATIC_FIELDS if row[name].dtype == bool]
        self._float_table = np.zeros((n, sum(row[name].size for name in self._float_fields)))
        self._bool_table = np.zeros((n, sum(row[name].size for name in self._bool_fields)), dtype=bool)
        self._static: dict[str, np.ndarray] = {}
        for table, names in ((self._float_table, self._float_fields), (self._bool_table, self._bool_fields)):
            offset = 0
            for name in names:
                size = row[name].size
                self._static[name] = table[:, offset : offset + size].reshape(n, *row[name].shape)
                offset += size
        self.vehicle = np.zeros((n, 7))
        self.obstacle_positions = np.full((n, k, 2), _FAR)
        self.obstacle_velocities = np.zeros((n, k, 2))
        self.obstacle_distances = np.full((n, k), _FAR)
        self.detected = np.zeros((n, k), dtype=bool)
        self.in_unsafe_zone = np.zeros((n, k), dtype=bool)
        self.target_distance = np.zeros(n)  # rho_t after the last step, m
        self._approach = np.zeros(n)  # rho_t before the last step less after it, m
        self._flags = np.zeros((n, 3), dtype=bool)
        # Inside the target circle is "success" here; info's is_success also needs no collision.
        self.collision, self.out_of_bounds, self.success = self._flags[:, 0], self._flags[:, 1], self._flags[:, 2]
        self._observations = np.zeros((n, *self.single_observation_space.shape), dtype=np.float32)
        self.min_distances = np.full((n, k), _FAR)
        self.steps = np.zeros(n, dtype=np.int64)
        self._pending = np.zeros((n, self.action_delay))
        self._stuck = np.full(n, np.nan)
        self._needs_reset = np.zeros(n, dtype=bool)
        kind = self.observation_type
        self._blind = getattr(kind, "blind", False)
        kernels = compiled_vector_kernels()
        self._post_step = None if kernels is None or isinstance(kind, SonarObservation) else kernels["post_step"]
        self._move_kernel = None if kernels is None else kernels["move_obstacles"]
        self._noise_table = np.zeros((n, k, 2))
        config = self.reward_config
        self._coefficients = np.asarray(
            [
                config.k_t,
                config.k_o1,
                config.effective_k_o2,
                config.unsafe_penalty,
                config.collision_penalty,
                config.out_of_bounds_penalty,
                config.success_bonus,
                config.k_p,
            ]
        )
        self._sonar_angles = (
            np.asarray(self.observation_type._angles) if isinstance(self.observation_type, SonarObservation) else None
        )

    # Layouts -----------------------------------------------------------------------------------------------

    def _row(self, layout: ScenarioSpec) -> dict[str, np.ndarray]:
        """A layout's constants and initial state as arrays padded to ``slots`` obstacles (cached per process)."""
        if len(layout.obstacles) > self.slots:
            count = len(layout.obstacles)
            raise ValueError(f"layout {layout.name} has {count} obstacles, the batch holds {self.slots}")
        if (layout.dt, layout.substeps, layout.perturbations.action_delay) != (
            self.dt,
            self.substeps,
            self.action_delay,
        ):
            raise ValueError("every layout of a batch must share dt, substeps and action_delay")
        return _layout_arrays(layout, self.slots, self.model)

    def _layout_row(self, layout_seed: int) -> dict[str, np.ndarray]:
        """The row of a layout seed with its packed ``_float`` and ``_bool`` table rows (cached)."""
        key = layout_seed if self.scenario.randomised else 0
        row = self._rows.get(key)
        if row is None:
            row = self._rows[key] = self._row(self.template.layout_for_seed(key))
        return row

    def layout(self, index: int) -> ScenarioSpec:
        """The layout sub-env ``index`` runs in (env kwargs applied)."""
        return self.template.layout_for_seed(int(self.layout_seed[index]) if self.scenario.randomised else 0)

    # Reset -------------------------------------------------------------------------------------------------

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every sub-env (or those of ``options["reset_mask"]``); sub-env ``i`` gets seed ``seed + i``."""
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        indices = np.arange(self.num_envs) if mask is None else np.flatnonzero(np.asarray(mask, dtype=bool))
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset got {len(seeds)} seeds for {self.num_envs} envs")
        layout_seeds = options.pop("layout_seed", None)
        if layout_seeds is not None and isinstance(layout_seeds, (int, np.integer)):
            layout_seeds = [int(layout_seeds)] * self.num_envs
        for i in indices:
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        self._reset_envs(indices, seeds, layout_seeds)
        self._needs_reset[indices] = False
        if self._post_step is None:
            self._observations[indices] = self._observe(indices)
        if self._blind:
            blind_out(self._observations)
        return self._observations.copy(), self._info(np.zeros(self.num_envs, dtype=bool), {})

    def _reset_envs(
        self, indices: np.ndarray, seeds: Sequence[int | None], layout_seeds: Sequence[int] | None = None
    ) -> None:
        """Draw the layouts of ``indices`` (as ``AUVEnv.reset``) and put their initial state in place."""
        if len(indices) == 0:
            return
        if self.scenario.randomised:
            for i in indices:
                if layout_seeds is not None:
                    self.layout_seed[i] = int(layout_seeds[i])
                elif seeds[i] is not None:
                    self.layout_seed[i] = int(seeds[i])
                else:
                    self.layout_seed[i] = int(self._rngs[i].integers(TRAIN_SEEDS.start, TRAIN_SEEDS.stop))
        if self._draws_barriers:
            self._put_barrier_layouts(indices)
        else:
            self._put_layout_rows(indices)
        self.steps[indices] = 0
        self._pending[indices] = 0.0
        self._stuck[indices] = np.nan
        self.in_unsafe_zone[indices] = False
        if self._post_step is not None:  # events and the first observation (into self._observations)
            self.min_distances[indices] = np.inf
            self._compiled_post_step(indices, np.zeros((len(TERM_NAMES), self.num_envs)), np.zeros(self.num_envs))
            return
        self._events(indices)
        self.min_distances[indices] = np.where(self._static["mask"][indices], self.obstacle_distances[indices], np.nan)

    def _put_layout_rows(self, indices: np.ndarray) -> None:
        """Copy the (cached) rows of the layouts of ``indices`` into the tables."""
        rows = [self._layout_row(int(self.layout_seed[i])) for i in indices]
        for name, table in (("_float", self._float_table), ("_bool", self._bool_table), ("vehicle", self.vehicle)):
            table[indices] = rows[0][name] if len(rows) == 1 else np.stack([row[name] for row in rows])
        for name, array in (("positions", self.obstacle_positions), ("velocities", self.obstacle_velocities)):
            array[indices] = rows[0][name] if len(rows) == 1 else np.stack([row[name] for row in rows])

    def _put_barrier_layouts(self, indices: np.ndarray) -> None:
        """Draw the barrier layouts of ``indices`` in one compiled call and write their tables directly, with
        the floats :func:`_layout_arrays` gives for their specs (no spec is built; a test compares both)."""
        config = self.scenario.random
        obstacles, scalars = draw_arrays(config, self.layout_seed[indices])
        s = self._static
        first = self.template.layout
        mask = np.arange(self.slots)[None, :] < scalars[:, 8:9]
        moving = mask & (obstacles[..., 3] == 1.0)
        radius = obstacles[..., 2]
        end_a, end_b = obstacles[..., 4:6], obstacles[..., 6:8]
        length = np.where(moving, np.hypot(end_b[..., 0] - end_a[..., 0], end_b[..., 1] - end_a[..., 1]), 1.0)
        speed = np.where(moving, obstacles[..., 8], 0.0)
        s["mask"][indices] = mask
        s["radius"][indices] = np.where(mask, radius, 1.0)
        s["collision_radius"][indices] = np.where(mask, radius + first.collision_margin, -1.0)
        s["unsafe_radius"][indices] = np.where(mask, radius + first.unsafe_margin, -1.0)
        s["detection_radius"][indices] = np.where(mask, radius + first.sensor_range, -1.0)
        s["moving"][indices] = moving
        s["end_a"][indices] = np.where(moving[..., None], end_a, 0.0)
        s["unit"][indices] = np.where(moving[..., None], (end_b - end_a) / length[..., None], 0.0)
        s["length"][indices] = length
        s["speed"][indices] = speed
        s["target"][indices] = scalars[:, 3:5]
        failed = scalars[:, 7] >= 0.0
        s["failure_step"][indices] = np.where(failed, scalars[:, 7], np.inf)
        s["failure_stuck"][indices] = False
        s["failure_factor"][indices] = np.where(failed, config.rudder_failure_factor, 1.0)
        for name, value in self._shared_fields.items():
            s[name][indices] = value
        s["range_std"][indices] = first.perturbations.range_noise_std
        s["bearing_std"][indices] = first.perturbations.bearing_noise_std
        scale = np.where(moving, np.where(obstacles[..., 9] == 1.0, 1.0, -1.0) * speed / length, 0.0)
        self.obstacle_velocities[indices] = (end_b - end_a) * scale[..., None]
        self.obstacle_positions[indices] = np.where(mask[..., None], obstacles[..., 0:2], _FAR)
        cos, sin, initial_state = math.cos, math.sin, self.model.initial_state
        for row, i in enumerate(indices):  # math's cos and sin, as Current.velocity and initial_state use
            current_speed, direction = float(scalars[row, 5]), float(scalars[row, 6])
            current = (current_speed * cos(direction), current_speed * sin(direction))
            s["current"][i] = current
            self.vehicle[i] = initial_state(scalars[row, 0], scalars[row, 1], scalars[row, 2], current_xy=current)

    # Step --------------------------------------------------------------------------------------------------

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        commands = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        if commands.shape[1] != 1:
            raise ValueError(f"actions must hold one rudder command per env, got shape {np.shape(actions)}")
        commands = commands[:, 0]
        resetting = self._needs_reset.copy() if self.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP else None
        active = ~resetting if resetting is not None else np.ones(self.num_envs, dtype=bool)
        if not np.isfinite(commands[active]).all():
            bad = np.flatnonzero(active & ~np.isfinite(commands))
            raise ValueError(f"actions (rudder commands) must be finite, got {commands[bad]} for envs {bad}")
        commands = np.where(active, np.minimum(np.maximum(commands, -1.0), 1.0), 0.0) * self.model.delta_max
        self._advance_vehicle(self._applied_commands(commands))
        self._move_obstacles()
        self.steps += 1
        if self._post_step is not None:
            term_rows, rewards = np.zeros((len(TERM_NAMES), self.num_envs)), np.zeros(self.num_envs)
            self._compiled_post_step(np.flatnonzero(active), term_rows, rewards)
            terms = dict(zip(TERM_NAMES, term_rows))
        else:
            entered = self._events(slice(None))
            self.min_distances = np.minimum(self.min_distances, self.obstacle_distances)
            terms = self._reward_terms(entered)
            rewards = sum(terms[name] for name in TERM_NAMES)  # reward.total_reward, in Eq. 16's order
        terminated = self.collision | self.success | self.out_of_bounds
        truncated = self.steps >= self.max_episode_steps
        ended = terminated | truncated
        if resetting is not None and resetting.any():
            indices = np.flatnonzero(resetting)
            self._reset_envs(indices, [None] * self.num_envs)
            rewards[indices] = 0.0
            terminated[indices] = False
            truncated[indices] = False
            ended[indices] = False
            for value in terms.values():
                value[indices] = 0.0
        if self._post_step is None:
            self._observations = self._observe(slice(None))
        if self._blind:
            blind_out(self._observations)
        info = self._info(ended, terms)
        if resetting is not None:
            self._needs_reset = ended
        return self._observations.copy(), rewards, terminated, truncated, info

    def _compiled_post_step(self, rows: np.ndarray, terms: np.ndarray, rewards: np.ndarray) -> None:
        """Events, reward terms and observations of the sub-envs ``rows`` in one compiled loop
        (:mod:`auvbench.vector_kernels`), drawing their sensor noise first as the single env does."""
        s = self._static
        n = self.num_envs
        range_on = np.zeros(n, dtype=bool)
        bearing_on = np.zeros(n, dtype=bool)
        noise = self._noise_table
        for j in rows[(s["range_std"][rows] > 0.0) | (s["bearing_std"][rows] > 0.0)]:
            count = int(s["mask"][j].sum())
            z = self._noise(int(j), count, with_bearing=True)
            range_on[j] = s["range_std"][j] > 0.0
            bearing_on[j] = s["bearing_std"][j] > 0.0
            if range_on[j]:
                noise[j, :count, 0] = s["range_std"][j] * z[:, 0]
            if bearing_on[j]:
                noise[j, :count, 1] = s["bearing_std"][j] * z[:, -1]
        oracle = isinstance(self.observation_type, OracleObservation)
        self._post_step(
            rows,
            self.vehicle,
            self.obstacle_positions,
            s["mask"],
            s["radius"],
            s["collision_radius"],
            s["unsafe_radius"],
            s["target"],
            s["target_radius"],
            s["arena"],
            s["target_scale"],
            s["spans"],
            s["diagonal"] if oracle else s["sensor_range"],
            s["sensor_range"],
            noise,
            range_on,
            bearing_on,
            self._coefficients,
            self.reward_config.unsafe_penalty_mode == "once",
            oracle,
            self.in_unsafe_zone,
            self.target_distance,
            self.min_distances,
            self.obstacle_distances,
            self.detected,
            self._flags,
            terms,
            rewards,
            self._observations,
            np.empty((self.slots, 2)),
        )

    def _applied_commands(self, commands: np.ndarray) -> np.ndarray:
        """``World.applied_rudder_command`` over the batch: the action delay, then the rudder failure."""
        if self.action_delay:
            delayed = self._pending[:, 0].copy()
            self._pending[:, :-1] = self._pending[:, 1:]
            self._pending[:, -1] = commands
            commands = delayed
        s = self._static
        failed = self.steps >= s["failure_step"]
        if not failed.any():
            return commands
        stuck = failed & s["failure_stuck"]
        newly_stuck = stuck & np.isnan(self._stuck)
        self._stuck[newly_stuck] = self.vehicle[newly_stuck, 6]
        weakened = failed & ~s["failure_stuck"]
        commands = np.where(weakened, commands * s["failure_factor"], commands)
        return np.where(stuck, self._stuck, commands)

    def _advance_vehicle(self, commands: np.ndarray) -> None:
        self.vehicle = self._step_dynamics(self.vehicle, commands, self._static["current"], self.dt, self.substeps)

    def _move_obstacles(self) -> None:
        """``scripted_obstacle_velocity`` (world.py) over the batch; static obstacles stay put."""
        s = self._static
        moving = s["moving"]
        if not moving.any():
            return
        dt = self.dt
        if self._move_kernel is not None:
            self._move_kernel(
                self.obstacle_positions,
                self.obstacle_velocities,
                moving,
                s["end_a"],
                s["unit"],
                s["length"],
                s["speed"],
                dt,
                END_TOLERANCE,
            )
            return
        position, velocity = self.obstacle_positions, self.obstacle_velocities
        px, py = position[..., 0], position[..., 1]
        ax, ay = s["end_a"][..., 0], s["end_a"][..., 1]
        ux, uy = s["unit"][..., 0], s["unit"][..., 1]
        length = s["length"]
        along = (px - ax) * ux + (py - ay) * uy
        heading_b = velocity[..., 0] * ux + velocity[..., 1] * uy > 0.0
        direction = np.where(
            along >= length - END_TOLERANCE, -1.0, np.where(along <= END_TOLERANCE, 1.0, np.where(heading_b, 1.0, -1.0))
        )
        travelled = np.minimum(np.maximum(along + direction * s["speed"] * dt, 0.0), length)
        vx = (ax + travelled * ux - px) / dt
        vy = (ay + travelled * uy - py) / dt
        new_velocity = np.stack([np.where(moving, vx, 0.0), np.where(moving, vy, 0.0)], axis=-1)
        moved = np.stack([px + new_velocity[..., 0] * dt, py + new_velocity[..., 1] * dt], axis=-1)
        self.obstacle_positions = np.where(moving[..., None], moved, position)
        self.obstacle_velocities = new_velocity

    def _events(self, rows: np.ndarray | slice) -> np.ndarray:
        """``World._events`` for the sub-envs ``rows``: sets distances and flags; returns "entered an unsafe zone"."""
        s = self._static
        vehicle = self.vehicle[rows]
        x, y = vehicle[:, 0], vehicle[:, 1]
        positions = self.obstacle_positions[rows]
        mask = s["mask"][rows]
        distances = np.hypot(positions[..., 0] - x[:, None], positions[..., 1] - y[:, None])
        unsafe = (distances <= s["unsafe_radius"][rows]) & mask
        entered = (unsafe & ~self.in_unsafe_zone[rows]).any(axis=1)
        arena, target = s["arena"][rows], s["target"][rows]
        self.obstacle_distances[rows] = np.where(mask, distances, np.nan)
        self.detected[rows] = (distances <= s["detection_radius"][rows]) & mask
        self.in_unsafe_zone[rows] = unsafe
        self.collision[rows] = ((distances <= s["collision_radius"][rows]) & mask).any(axis=1)
        self.out_of_bounds[rows] = ~((arena[:, 0] <= x) & (x <= arena[:, 1]) & (arena[:, 2] <= y) & (y <= arena[:, 3]))
        rho_t = np.hypot(target[:, 0] - x, target[:, 1] - y)
        self.success[rows] = rho_t <= s["target_radius"][rows]
        self._approach[rows] = self.target_distance[rows] - rho_t  # meaningless at a reset, where no term is paid
        self.target_distance[rows] = rho_t
        return entered

    def _reward_terms(self, entered: np.ndarray) -> dict[str, np.ndarray]:
        """``reward.reward_terms`` (Eq. 11, 13, 15) over the batch, with the same arithmetic."""
        config, s = self.reward_config, self._static
        x, y, psi = self.vehicle[:, 0], self.vehicle[:, 1], self.vehicle[:, 2]
        target = s["target"]
        rho_bar_t = np.hypot(target[:, 0] - x, target[:, 1] - y) / s["target_scale"]
        desired = np.arctan2(target[:, 1] - y, target[:, 0] - x)
        r_t = -config.k_t * (rho_bar_t + np.abs(_wrap(psi - desired)) / _PI)
        surface = np.where(self.detected, self.obstacle_distances - s["radius"], np.inf)
        nearest = surface.argmin(axis=1)
        rows = np.arange(self.num_envs)
        any_detected = self.detected.any(axis=1)
        px = self.obstacle_positions[rows, nearest, 0] - x
        py = self.obstacle_positions[rows, nearest, 1] - y
        cos_psi, sin_psi = np.cos(psi), np.sin(psi)
        alpha = np.arctan2(-sin_psi * px + cos_psi * py, cos_psi * px + sin_psi * py)
        e_r = np.where(self.in_unsafe_zone[rows, nearest], 1.0, 0.0)
        k_o = config.k_o1 + e_r * config.effective_k_o2
        rho_bar_o = np.where(any_detected, surface[rows, nearest], 0.0) / s["sensor_range"]
        r_o = np.where(any_detected, -k_o * ((1.0 - rho_bar_o) + (1.0 - np.abs(alpha / _PI))), 0.0)
        charged = entered if config.unsafe_penalty_mode == "once" else self.in_unsafe_zone.any(axis=1)
        return {
            "target": r_t,
            "obstacle": r_o,
            "unsafe": np.where(charged, config.unsafe_penalty, 0.0),
            "collision": np.where(self.collision, config.collision_penalty, 0.0),
            "out_of_bounds": np.where(self.out_of_bounds, config.out_of_bounds_penalty, 0.0),
            "success": np.where(self.success & ~self.collision, config.success_bonus, 0.0),
            "progress": config.k_p * self._approach,
        }

    # Observation -------------------------------------------------------------------------------------------

    @staticmethod
    def _index(rows: np.ndarray | slice, local: int) -> int:
        """The sub-env index of position ``local`` in ``rows``."""
        return int(local) if isinstance(rows, slice) else int(rows[local])

    def _noise(self, row: int, count: int, with_bearing: bool) -> np.ndarray | None:
        """Standard normals of sub-env ``row`` in the single env's order: per item (range, then bearing)."""
        s = self._static
        columns = int(s["range_std"][row] > 0.0) + int(with_bearing and s["bearing_std"][row] > 0.0)
        return self._rngs[row].standard_normal((count, columns)) if columns else None

    def _measured(self, rows: np.ndarray | slice) -> tuple[np.ndarray, np.ndarray]:
        """Centre distance (Eq. 2) and bearing (Eq. 3) of every obstacle, with the sensor noise."""
        s = self._static
        vehicle = self.vehicle[rows]
        x, y, psi = vehicle[:, 0:1], vehicle[:, 1:2], vehicle[:, 2:3]
        positions = self.obstacle_positions[rows]
        dx = positions[..., 0] - x
        dy = positions[..., 1] - y
        cos_psi, sin_psi = np.cos(psi), np.sin(psi)
        x_r = cos_psi * dx + sin_psi * dy
        y_r = -sin_psi * dx + cos_psi * dy
        rho, alpha = np.hypot(x_r, y_r), np.arctan2(y_r, x_r)
        noisy = (s["range_std"][rows] > 0.0) | (s["bearing_std"][rows] > 0.0)
        for local in np.flatnonzero(noisy):
            j = self._index(rows, local)
            n = int(s["mask"][j].sum())
            z = self._noise(j, n, with_bearing=True)
            range_std, bearing_std = s["range_std"][j], s["bearing_std"][j]
            if range_std > 0.0:
                rho[local, :n] = np.maximum(0.0, rho[local, :n] + range_std * z[:, 0])
            if bearing_std > 0.0:
                alpha[local, :n] = _wrap(alpha[local, :n] + bearing_std * z[:, -1])
        return rho, alpha

    def _header(self, rows: np.ndarray | slice, out: np.ndarray) -> None:
        """``observations.header`` (Eq. 4) into ``out[:, :4]``."""
        s = self._static
        vehicle = self.vehicle[rows]
        x, y = vehicle[:, 0], vehicle[:, 1]
        target, spans = s["target"][rows], s["spans"][rows]
        out[:, 0] = vehicle[:, 2] / _PI
        out[:, 1] = np.arctan2(target[:, 1] - y, target[:, 0] - x) / _PI
        out[:, 2] = _clip((target[:, 0] - x) / spans[:, 0])
        out[:, 3] = _clip((target[:, 1] - y) / spans[:, 1])

    def _observe(self, rows: np.ndarray | slice) -> np.ndarray:
        """The float32 observations of the sub-envs ``rows`` (an index array or ``slice(None)``, all)."""
        n = self.num_envs if isinstance(rows, slice) else len(rows)
        out = np.empty((n, *self.single_observation_space.shape), dtype=np.float32)
        self._header(rows, out)
        kind = self.observation_type
        if isinstance(kind, SonarObservation):
            out[:, 4:] = self._sonar(rows)
            return out
        s = self._static
        rho, alpha = self._measured(rows)
        mask = s["mask"][rows]
        radius = s["radius"][rows]
        if isinstance(kind, EventTriggeredObservation):
            sensor_range = s["sensor_range"][rows, None]
            visible = (rho <= radius + sensor_range) & mask
            rho_bar = (rho - radius) / sensor_range
        elif isinstance(kind, OracleObservation):
            visible = mask
            rho_bar = (rho - radius) / s["diagonal"][rows, None]
        else:
            raise TypeError(f"no batched version of observation type {type(kind).__name__}")
        alpha_bar = alpha / _PI
        key = np.where(visible, rho_bar, np.inf)
        order = key.argmin(axis=1)[:, None]
        if kind.slots > 1 or ((key == np.take_along_axis(key, order, axis=1)) & visible).sum(axis=1).max() > 1:
            # The single env sorts (rho_bar, alpha_bar) pairs: exact distance ties are broken by bearing.
            order = np.lexsort((np.where(visible, alpha_bar, np.inf), key), axis=-1)[:, : kind.slots]
        width = order.shape[1]
        picked_visible = np.take_along_axis(visible, order, axis=1)
        picked_rho = _clip(np.take_along_axis(rho_bar, order, axis=1))
        picked_alpha = _clip(np.take_along_axis(alpha_bar, order, axis=1))
        out[:, 4 : 4 + 2 * width : 2] = np.where(picked_visible, picked_rho, 1.0)
        out[:, 5 : 5 + 2 * width : 2] = np.where(picked_visible, picked_alpha, 1.0)
        out[:, 4 + 2 * width :] = 1.0  # slots beyond the obstacle count: undetected
        return out

    def _sonar(self, rows: np.ndarray | slice) -> np.ndarray:
        """``SonarObservation.observe`` over the batch: rays x obstacles, nearest surface hit per ray."""
        s = self._static
        vehicle = self.vehicle[rows]
        x, y = vehicle[:, 0, None, None], vehicle[:, 1, None, None]
        heading = vehicle[:, 2, None] + self._sonar_angles[None, :]
        cx, cy = np.cos(heading)[..., None], np.sin(heading)[..., None]
        positions = self.obstacle_positions[rows][:, None, :, :]
        radius = s["radius"][rows][:, None, :]
        ox, oy = positions[..., 0] - x, positions[..., 1] - y
        along = ox * cx + oy * cy
        perpendicular_sq = ox * ox + oy * oy - along * along
        hits_circle = (perpendicular_sq <= radius * radius) & s["mask"][rows][:, None, :]
        half_chord = np.sqrt(np.where(hits_circle, radius * radius - perpendicular_sq, 0.0))
        entry = along - half_chord
        candidate = np.where(entry < 0.0, np.where(along + half_chord >= 0.0, 0.0, np.inf), entry)
        sensor_range = s["sensor_range"][rows, None]
        hit = np.minimum(sensor_range, np.where(hits_circle, candidate, np.inf).min(axis=2))
        for local in np.flatnonzero(s["range_std"][rows] > 0.0):
            j = self._index(rows, local)
            z = self._noise(j, len(self._sonar_angles), with_bearing=False)
            hit[local] = np.minimum(s["sensor_range"][j], np.maximum(0.0, hit[local] + s["range_std"][j] * z[:, 0]))
        return hit / sensor_range

    # Info --------------------------------------------------------------------------------------------------

    def _info(self, ended: np.ndarray, terms: dict[str, np.ndarray]) -> dict[str, Any]:
        s = self._static
        info: dict[str, Any] = {
            "is_success": self.success & ~self.collision,
            "collision": self.collision.copy(),
            "out_of_bounds": self.out_of_bounds.copy(),
            "unsafe": self.in_unsafe_zone.any(axis=1),
            "layout_seed": self.layout_seed.copy(),
            "position": self.vehicle[:, :2].copy(),
            "heading": self.vehicle[:, 2].copy(),
            "obstacle_distances": np.where(s["mask"], self.obstacle_distances, np.nan),
        }
        if self.template._array_info:
            return self._array_info(info, terms)
        if terms:
            info["reward_terms"] = terms
        if ended.any():
            info["min_distance"] = np.where(ended[:, None], self.min_distances, np.nan)
            info["min_clearance"] = info["min_distance"] - np.where(s["mask"], s["radius"], np.nan)
            info["_min_distance"] = info["_min_clearance"] = ended
        return info

    def _array_info(self, info: dict[str, Any], terms: dict[str, np.ndarray]) -> dict[str, Any]:
        """``info_format="arrays"`` (:mod:`auvbench.array_info`): the single env's keys with a batch axis."""
        s = self._static
        mask = s["mask"]
        minima = np.where(mask, self.min_distances, np.nan)
        info.update(
            speed=np.hypot(self.vehicle[:, 3], self.vehicle[:, 4]),
            rudder=self.vehicle[:, 6].copy(),
            obstacle_positions=np.where(mask[:, :, None], self.obstacle_positions, np.nan),
            detected=self.detected & mask,
            in_unsafe_zone=self.in_unsafe_zone & mask,
        )
        for name in TERM_NAMES:
            info[REWARD_PREFIX + name] = terms[name].copy() if terms else np.zeros(self.num_envs)
        info["min_distance"] = minima
        info["min_clearance"] = minima - np.where(mask, s["radius"], np.nan)
        return info

    @property
    def autoreset_mode(self) -> AutoresetMode:
        """The autoreset mode (also ``metadata["autoreset_mode"]``), the attribute gymnasium's own vector envs have."""
        return self.metadata["autoreset_mode"]

    def close_extras(self, **kwargs: Any) -> None:
        self.template.close()


def rollout_batch(
    policy_fn_batch: Callable[[np.ndarray], Any],
    env_id: str,
    seeds: Sequence[int],
    env_kwargs: dict[str, Any] | None = None,
    *,
    batch_size: int = 1024,
) -> list[EpisodeRecord]:
    """One episode per seed (``reset(seed=seed)``, as ``auvbench.evaluate.rollout.run_episode``), batched.

    ``policy_fn_batch`` maps observations ``(n, obs_dim)`` to actions ``(n, 1)`` (or ``(n,)``). Episodes run
    ``batch_size`` at a time; the records equal those of the single env episode for episode (same seeds,
    same floats to 1e-9), in the order of ``seeds``.
    """
    spec = gym.spec(env_id)
    kwargs = {**spec.kwargs, **(env_kwargs or {})}
    seeds = [int(seed) for seed in seeds]
    records: list[EpisodeRecord] = []
    for start in range(0, len(seeds), batch_size):
        chunk = seeds[start : start + batch_size]
        env = AUVVectorEnv(
            len(chunk), max_episode_steps=spec.max_episode_steps, autoreset_mode=AutoresetMode.DISABLED, **kwargs
        )
        records.extend(_rollout_chunk(env, policy_fn_batch, chunk))
        env.close()
    return records


def _rollout_chunk(env: AUVVectorEnv, policy: Callable[[np.ndarray], Any], seeds: list[int]) -> list[EpisodeRecord]:
    observations, _ = env.reset(seed=seeds)
    n = env.num_envs
    positions = [env.vehicle[:, :2].copy()]
    obstacle_positions = [env.obstacle_positions.copy()]
    distances = [env.obstacle_distances.copy()]
    detected, unsafe, rewards = [], [], []
    length = np.zeros(n, dtype=np.int64)
    running = np.ones(n, dtype=bool)
    ends = {name: np.zeros(n, dtype=bool) for name in ("is_success", "collision", "out_of_bounds")}
    while running.any():
        actions = np.asarray(policy(observations), dtype=np.float64).reshape(n, -1)
        observations, reward, terminated, truncated, info = env.step(np.where(running[:, None], actions, 0.0))
        positions.append(env.vehicle[:, :2].copy())
        obstacle_positions.append(env.obstacle_positions.copy())
        distances.append(env.obstacle_distances.copy())
        detected.append(env.detected.copy())
        unsafe.append(env.in_unsafe_zone.copy())
        rewards.append(reward)
        length += running
        finished = running & (terminated | truncated)
        for name, flags in ends.items():
            flags[finished] = info[name][finished]
        running &= ~finished
    records = []
    stacked = {
        "positions": np.stack(positions, axis=1),
        "obstacle_positions": np.stack(obstacle_positions, axis=1),
        "obstacle_distances": np.stack(distances, axis=1),
        "detected": np.stack(detected, axis=1),
        "in_unsafe_zone": np.stack(unsafe, axis=1),
        "rewards": np.stack(rewards, axis=1),
    }
    for i in range(n):
        count = len(env.layout(i).obstacles)
        steps = int(length[i])
        records.append(
            EpisodeRecord(
                positions=stacked["positions"][i, : steps + 1],
                obstacle_positions=stacked["obstacle_positions"][i, : steps + 1, :count],
                obstacle_radii=np.asarray([o.radius for o in env.layout(i).obstacles], float),
                obstacle_distances=stacked["obstacle_distances"][i, : steps + 1, :count],
                detected=stacked["detected"][i, :steps, :count],
                in_unsafe_zone=stacked["in_unsafe_zone"][i, :steps, :count],
                rewards=stacked["rewards"][i, :steps],
                success=bool(ends["is_success"][i]),
                collision=bool(ends["collision"][i]),
                out_of_bounds=bool(ends["out_of_bounds"][i]),
                seed=seeds[i],
            )
        )
    return records
