"""The native batched env: :class:`AUVVectorEnv`, arrays over the batch (SPEC §2-§5).

``gymnasium.make_vec("auvbench/RandomDynamic-v0", num_envs=1024)`` returns it (every id registers it as its
``vector_entry_point``). Sub-environment ``i`` is :class:`~auvbench.env.AUVEnv` with the same kwargs, and gives
the same trajectories to 1e-9 for the same seeds and actions (``tests/test_vector_env.py`` checks every id):

* Seeding as gymnasium's vector envs: ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (a list gives one seed
  per env); each sub-env has its own generator, used exactly as the single env uses its ``np_random`` (the
  random layout seed of a reset without seed, then the sensor noise), so noisy variants draw the same numbers
  (in one compiled loop over the sub-envs' generators, :func:`auvbench.vector_kernels.sensor_noise`).
* Random layouts come from each sub-env's layout seed (``options["layout_seed"]``, an int or one per env, else
  the reset seed, else a training seed drawn from its generator), like the single env.
* Autoreset: gymnasium 1.x's next-step mode (default): the step after an episode ends resets that sub-env
  (its action is ignored; reward 0, not terminated, not truncated, the reset's observation). ``autoreset_mode=
  "Disabled"`` leaves finished sub-envs running until ``reset(options={"reset_mask": mask})``.
* Compute: state in ``(num_envs, max_obstacles)`` arrays (layouts with fewer obstacles are padded with masked
  slots). Events, reward, obstacle motion and the et/oracle observation run in the loops of
  :mod:`auvbench.vector_kernels`, compiled by numba (a dependency) or, without it, as the same plain-Python
  functions; the sonar observation takes its header from them and casts its rays in numpy. The dynamics run
  compiled over the batch (``remus100`` vectorised, to about 1e-14 of the scalar kernel; ``nomoto`` the scalar
  kernel, the same floats; see :func:`auvbench.accel.batch_stepper`), or without numba the scalar kernel row
  by row in plain Python (``VehicleModel.step_batch``).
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

from auvbench.accel import (
    batch_stepper,
    check_num_threads,
    generator_list,
    kernel_threads,
    numba_available,
    vector_kernel_functions,
)
from auvbench.array_info import REWARD_PREFIX
from auvbench.dynamics import VehicleModel
from auvbench.env import AUVEnv
from auvbench.metrics import EpisodeRecord
from auvbench.observations import EventTriggeredObservation, OracleObservation, SonarObservation, blind_out
from auvbench.reward import TERM_NAMES, coefficient_vector, named_terms
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, ScenarioSpec, checked_layout_seed
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig, draw_arrays
from auvbench.vector_kernels import StepArrays
from auvbench.world import END_TOLERANCE, initial_obstacle_velocity

_FAR = 1.0e6  # m: where padded obstacle slots sit (they are masked out everywhere as well)

# Per-layout constants and initial state, one row per sub-env (shapes without the batch axis).
_STATIC_FIELDS = (
    "mask", "radius", "collision_radius", "unsafe_radius", "moving", "end_a", "unit",
    "length", "speed", "target", "target_radius", "arena", "target_scale", "spans", "diagonal", "sensor_range",
    "current", "range_std", "bearing_std", "failure_step", "failure_stuck", "failure_factor",
)  # fmt: skip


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

    def padded(values: list, fill: Any) -> np.ndarray:  # (k,) or (k, 2) even for a layout without obstacles
        return np.asarray(list(values) + [fill] * pad, dtype=float).reshape(k, *np.shape(fill))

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
    """``num_envs`` copies of :class:`~auvbench.env.AUVEnv` stepped together over arrays (see the module doc).

    Args:
        num_envs: number of sub-environments.
        scenario: a registered scenario name (or :class:`~auvbench.scenarios.Scenario`).
        max_episode_steps: truncation limit (the registration's, passed by ``make_vec``); default the layout's.
        autoreset_mode: ``"NextStep"`` (default) or ``"Disabled"`` (a :class:`gymnasium.vector.AutoresetMode`).
        num_threads: threads for the compiled loops over sub-envs (numba's; default 1, which leaves the other
            cores to the learner; more pays only on free cores, see docs/speed.md). Any count gives the same
            floats; without numba the loops run in plain Python on one thread whatever the count. More than 1
            starts numba's threading layer: where that is GNU OpenMP (numba's choice on Linux without TBB), the
            process must not fork afterwards; start worker processes with "spawn" or "forkserver" (SB3's
            SubprocVecEnv default), or ``pip install tbb``.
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
        num_threads: int = 1,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        self.num_threads = check_num_threads(num_threads)
        if render_mode is not None:
            raise ValueError(
                "AUVVectorEnv does not render; use gymnasium.make_vec(..., vectorization_mode='sync'), with "
                "info_format='arrays' on the random ids (their per-obstacle info changes length with the layout)"
            )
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
        self._threaded = self.num_threads > 1 and numba_available()  # the loops compiled for threads
        self._rows: dict[int, dict[str, np.ndarray]] = {}
        # Barrier layouts (the v1 random scenarios) are drawn straight into the tables, many at once; env kwargs
        # that replace layout values take the spec path.
        self._draws_barriers = isinstance(self.scenario.random, BarrierLayoutConfig) and not self.template._overrides
        # One generator per sub-env, reseeded in place (the compiled noise loop holds them: accel.generator_list).
        self._rngs = [np.random.Generator(np.random.PCG64(0)) for _ in range(num_envs)]
        self._seeded = np.zeros(num_envs, dtype=bool)  # whether sub-env i's generator was seeded by a reset
        self._noise_generators: Sequence[np.random.Generator] | None = None  # built on the first noise draw
        n, k = num_envs, self.slots
        self.layout_seed = np.zeros(n, dtype=np.int64)
        # Every per-layout constant lives in one float table and one bool table (a reset is one row copy each);
        # self._static holds named views of their columns.
        row = self._row(first)
        self._float_fields = [name for name in _STATIC_FIELDS if row[name].dtype != bool]
        self._bool_fields = [name for name in _STATIC_FIELDS if row[name].dtype == bool]
        self._field_shapes = {name: row[name].shape for name in _STATIC_FIELDS}
        self._float_table = np.zeros((n, sum(row[name].size for name in self._float_fields)))
        self._bool_table = np.zeros((n, sum(row[name].size for name in self._bool_fields)), dtype=bool)
        self.vehicle = np.zeros((n, 7))
        self.obstacle_positions = np.full((n, k, 2), _FAR)
        self.obstacle_velocities = np.zeros((n, k, 2))
        self.obstacle_distances = np.full((n, k), _FAR)
        self.detected = np.zeros((n, k), dtype=bool)
        self.in_unsafe_zone = np.zeros((n, k), dtype=bool)
        self.target_distance = np.zeros(n)  # rho_t after the last step, m
        self._approach = np.zeros(n)  # rho_t before the last step less after it, m
        # The kernel's: collision, out of bounds, success, entered an unsafe zone, inside one.
        self._flags = np.zeros((n, 5), dtype=bool)
        self._obstacle_count = np.zeros(n, dtype=np.int64)  # of each sub-env's layout (its true mask entries)
        self._first_moving = np.zeros(n, dtype=np.int64)  # of each sub-env's layout: its first moving slot, or K
        self._make_views()
        self._observations = np.zeros((n, *self.single_observation_space.shape), dtype=np.float32)
        self.min_distances = np.full((n, k), _FAR)
        self.steps = np.zeros(n, dtype=np.int64)
        self._pending = np.zeros((n, self.action_delay))
        self._stuck = np.full(n, np.nan)
        self._needs_reset = np.zeros(n, dtype=bool)
        kind = self.observation_type
        if not isinstance(kind, (EventTriggeredObservation, OracleObservation, SonarObservation)):
            raise TypeError(f"no batched version of observation type {type(kind).__name__}")
        self._blind = getattr(kind, "blind", False)
        self._bind_compiled()
        self._zeros = np.zeros(n)  # the bearing std of sonar rays
        if self._draws_barriers:  # the fields every barrier layout of this scenario shares, from the first's row
            for name in ("target_radius", "arena", "target_scale", "spans", "diagonal", "sensor_range", "range_std",
                         "bearing_std"):  # fmt: skip
                self._static[name][:] = row[name]
        # The kernel writes the et/oracle observation; a sonar observation takes only its header (Eq. 4) from it.
        self._sonar_header = np.zeros((n, 4), dtype=np.float32) if isinstance(kind, SonarObservation) else None
        self._noise_table = np.zeros((n, k, 2))
        self._slot_keys = np.empty((n, k, 2))  # the kernel's scratch
        config = self.reward_config
        self._coefficients = np.asarray(coefficient_vector(config), dtype=np.float64)  # reward.COEFFICIENT_NAMES
        self._sonar_angles = (
            np.asarray(self.observation_type._angles) if isinstance(self.observation_type, SonarObservation) else None
        )

    def _make_views(self) -> None:
        """``self._static``: named views of the columns of the float and bool tables; ``collision``,
        ``out_of_bounds`` and ``success``: views of the kernel's flags (inside the target circle is "success"
        here; info's is_success also needs no collision)."""
        self._static: dict[str, np.ndarray] = {}
        for table, names in ((self._float_table, self._float_fields), (self._bool_table, self._bool_fields)):
            offset = 0
            for name in names:
                shape = self._field_shapes[name]
                size = math.prod(shape)
                self._static[name] = table[:, offset : offset + size].reshape(self.num_envs, *shape)
                offset += size
        self.collision, self.out_of_bounds, self.success = self._flags[:, 0], self._flags[:, 1], self._flags[:, 2]

    def _bind_compiled(self) -> None:
        """The dynamics and the loops of :mod:`auvbench.vector_kernels`, compiled for one thread or for threads."""
        self._step_dynamics = batch_stepper(self.model, parallel=self._threaded)
        kernels = vector_kernel_functions(parallel=self._threaded)
        self._post_step, self._move_kernel = kernels["post_step"], kernels["move_obstacles"]
        self._put_barriers, self._sensor_noise_kernel = kernels["put_barrier_layouts"], kernels["sensor_noise"]

    _VIEWS = ("_static", "collision", "out_of_bounds", "success")
    _COMPILED = ("_step_dynamics", "_post_step", "_move_kernel", "_put_barriers", "_sensor_noise_kernel")

    def __getstate__(self) -> dict[str, Any]:
        """Pickling and ``copy.deepcopy``: everything but the views of the tables and flags (a copied view would
        no longer see its table) and the compiled functions, which :meth:`__setstate__` rebuilds."""
        state = self.__dict__.copy()
        for name in (*self._VIEWS, *self._COMPILED):
            del state[name]
        state["_noise_generators"] = None  # a numba typed List of the generators: rebuilt from _rngs when needed
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._make_views()
        self._bind_compiled()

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
            layout_seeds = [layout_seeds] * self.num_envs
        if self.scenario.randomised:  # every seed checked before any sub-env changes
            for i in indices:
                if layout_seeds is not None:
                    checked_layout_seed(layout_seeds[i], f'options["layout_seed"][{i}]')
                elif seeds[i] is not None:
                    checked_layout_seed(seeds[i], f"the seed of sub-env {i}")
        for i in indices:
            if seeds[i] is not None or not self._seeded[i]:
                self._rngs[i].bit_generator.state = seeding.np_random(seeds[i])[0].bit_generator.state
                self._seeded[i] = True
        with kernel_threads(self.num_threads):
            self._reset_envs(indices, seeds, layout_seeds)
        self._needs_reset[indices] = False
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
        self._obstacle_count[indices] = self._static["mask"][indices].sum(axis=1)
        moving = self._static["moving"][indices]  # the barrier layouts put their movers last
        slots = moving.shape[1]
        self._first_moving[indices] = np.where(moving.any(axis=1), moving.argmax(axis=1), slots) if slots else 0
        self.in_unsafe_zone[indices] = False
        self.min_distances[indices] = np.inf  # events and the first observation (into self._observations)
        self._post_step_rows(indices, np.zeros((len(TERM_NAMES), self.num_envs)), np.zeros(self.num_envs))

    def _put_layout_rows(self, indices: np.ndarray) -> None:
        """Copy the (cached) rows of the layouts of ``indices`` into the tables."""
        rows = [self._layout_row(int(self.layout_seed[i])) for i in indices]
        for name, table in (("_float", self._float_table), ("_bool", self._bool_table), ("vehicle", self.vehicle)):
            table[indices] = rows[0][name] if len(rows) == 1 else np.stack([row[name] for row in rows])
        for name, array in (("positions", self.obstacle_positions), ("velocities", self.obstacle_velocities)):
            array[indices] = rows[0][name] if len(rows) == 1 else np.stack([row[name] for row in rows])

    def _put_barrier_layouts(self, indices: np.ndarray) -> None:
        """Draw the barrier layouts of ``indices`` in one compiled call and write their tables directly, with
        the floats :func:`_layout_arrays` gives for their specs (no spec is built; a test compares both). The
        fields every layout of the scenario shares were written once, at construction."""
        obstacles, scalars = draw_arrays(self.scenario.random, self.layout_seed[indices], parallel=self._threaded)
        s = self._static
        first = self.template.layout
        self._put_barriers(
            indices, obstacles, scalars, first.collision_margin, first.unsafe_margin,
            self.scenario.random.rudder_failure_factor, self.model.cruise_speed, _FAR,
            s["mask"], s["radius"], s["collision_radius"], s["unsafe_radius"], s["moving"], s["end_a"], s["unit"],
            s["length"], s["speed"], s["target"], s["failure_step"], s["failure_stuck"], s["failure_factor"],
            s["current"], self.vehicle, self.obstacle_positions, self.obstacle_velocities,
        )  # fmt: skip

    # Step --------------------------------------------------------------------------------------------------

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        with kernel_threads(self.num_threads):  # the compiled loops' thread count (any count: the same floats)
            return self._step(actions)

    def _step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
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
        term_rows, rewards = np.zeros((len(TERM_NAMES), self.num_envs)), np.zeros(self.num_envs)
        self._post_step_rows(np.flatnonzero(active), term_rows, rewards)
        terms = named_terms(term_rows)  # each term's row of the (terms, envs) array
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
        if self._blind:
            blind_out(self._observations)
        info = self._info(ended, terms)
        if resetting is not None:
            self._needs_reset = ended
        return self._observations.copy(), rewards, terminated, truncated, info

    def _post_step_rows(self, rows: np.ndarray, terms: np.ndarray, rewards: np.ndarray) -> None:
        """Events, reward terms and observations of the sub-envs ``rows`` in one loop
        (:func:`auvbench.vector_kernels.post_step`, compiled by numba), drawing their sensor noise first as the
        single env does; a sonar observation is then cast over the batch (:meth:`_sonar`)."""
        s = self._static
        noise = self._noise_table
        sonar = self._sonar_header is not None
        if sonar:  # the sonar draws its noise per ray, not per obstacle
            range_on = bearing_on = np.zeros(self.num_envs, dtype=bool)
        else:
            range_on, bearing_on = s["range_std"] > 0.0, s["bearing_std"] > 0.0
            noisy = rows[range_on[rows] | bearing_on[rows]]
            if noisy.size:
                self._sensor_noise(noisy, self._obstacle_count[noisy], out=noise)
        oracle = isinstance(self.observation_type, OracleObservation)
        arguments = StepArrays(
            rows=rows,
            vehicle=self.vehicle,
            positions=self.obstacle_positions,
            mask=s["mask"],
            radius=s["radius"],
            collision_radius=s["collision_radius"],
            unsafe_radius=s["unsafe_radius"],
            target=s["target"],
            target_radius=s["target_radius"],
            arena=s["arena"],
            target_scale=s["target_scale"],
            spans=s["spans"],
            scale=s["diagonal"] if oracle else s["sensor_range"],
            sensor_range=s["sensor_range"],
            noise=noise,
            range_noisy=range_on,
            bearing_noisy=bearing_on,
            coefficients=self._coefficients,
            charge_once=self.reward_config.unsafe_penalty_mode == "once",
            oracle=oracle,
            in_unsafe=self.in_unsafe_zone,
            target_distance=self.target_distance,
            min_distances=self.min_distances,
            distances=self.obstacle_distances,
            detected=self.detected,
            flags=self._flags,
            terms=terms,
            rewards=rewards,
            observations=self._sonar_header if sonar else self._observations,
            keys=self._slot_keys,
        )
        self._post_step(*arguments)
        if sonar:
            self._observations[rows, :4] = self._sonar_header[rows]
            self._observations[rows, 4:] = self._sonar(rows)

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
        self._move_kernel(
            self.obstacle_positions,
            self.obstacle_velocities,
            moving,
            self._first_moving,
            s["end_a"],
            s["unit"],
            s["length"],
            s["speed"],
            self.dt,
            END_TOLERANCE,
        )

    # Observation -------------------------------------------------------------------------------------------

    def _sensor_noise(
        self, rows: np.ndarray, items: np.ndarray, with_bearing: bool = True, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Range and bearing noise (m, rad) of the sub-envs ``rows``, for ``items[r]`` measured items each, written
        into ``out[rows[r], j]`` (a fresh ``(num_envs, max(items), 2)`` array by default, and returned); zero past a
        row's items and where a std is zero, and the rows of the other sub-envs not written.

        Drawn in the single env's order by :func:`auvbench.vector_kernels.sensor_noise` from each sub-env's own
        generator: per item its range, then its bearing, each only if its std is positive (``bearing_std * z`` is
        added to the bearing, ``range_std * z`` to the range, as ``EventTriggeredObservation.observe`` does)."""
        s = self._static
        bearing_std = s["bearing_std"] if with_bearing else self._zeros
        if self._noise_generators is None:
            self._noise_generators = generator_list(self._rngs)
        if out is None:
            out = np.empty((self.num_envs, int(items.max()) if items.size else 0, 2))
        self._sensor_noise_kernel(rows, items, s["range_std"], bearing_std, self._noise_generators, out)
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
        indices = np.arange(self.num_envs)[rows]
        local = np.flatnonzero(s["range_std"][indices] > 0.0)
        if local.size:
            noisy = indices[local]
            rays = np.full(len(noisy), len(self._sonar_angles))
            range_noise = self._sensor_noise(noisy, rays, with_bearing=False)[noisy, :, 0]
            hit[local] = np.minimum(sensor_range[local], np.maximum(0.0, hit[local] + range_noise))
        return hit / sensor_range

    # Info --------------------------------------------------------------------------------------------------

    def _info(self, ended: np.ndarray, terms: dict[str, np.ndarray]) -> dict[str, Any]:
        s = self._static
        info: dict[str, Any] = {
            "is_success": self.success & ~self.collision,
            "collision": self.collision.copy(),
            "out_of_bounds": self.out_of_bounds.copy(),
            "unsafe": self._flags[:, 4].copy(),  # in_unsafe_zone.any(axis=1), from the kernel
            "layout_seed": self.layout_seed.copy(),
            "position": self.vehicle[:, :2].copy(),
            "heading": self.vehicle[:, 2].copy(),
            "obstacle_distances": self.obstacle_distances.copy(),  # NaN in padded slots (the kernel writes them)
        }
        if self.template._array_info:
            return self._array_info(info, terms)
        if terms:
            info["reward_terms"] = terms
        if ended.any():  # only the rows that ended (the kernel keeps NaN in padded slots)
            rows = np.flatnonzero(ended)  # indices: cheaper than the mask for the few rows that end in a step
            minima = np.full_like(self.min_distances, np.nan)
            clearance = np.full_like(self.min_distances, np.nan)
            minima[rows] = self.min_distances[rows]
            clearance[rows] = minima[rows] - s["radius"][rows]
            info["min_distance"], info["min_clearance"] = minima, clearance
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
