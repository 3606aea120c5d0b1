"""Would a less dense barrier layout keep the SPEC §5 task properties? A screen of v4 candidates.

    python leaderboard/reference/pilot/v4_candidates.py --candidates a b c d --train-seeds 200 --test-seeds 300
    python leaderboard/reference/pilot/v4_candidates.py --candidates a --base dynamic   # full protocol: 500 / 1000

Sighted agents on the v3 main track pass each obstacle far more often than blind ones, but success compounds over
the five sequential obstacles (docs/main_track.md, "Where the held-out episodes end"). A v4 could have fewer
walls, or wider gaps. Every candidate here is a :func:`dataclasses.replace` of ``RandomStatic-v3`` or
``RandomDynamic-v3`` that changes :class:`~auvbench.scenarios.barrier_layouts.BarrierLayoutConfig` fields only, and
is measured with the library's own :func:`auvbench.properties.measure` (the blind family's best route chosen on
training seeds ``0..N-1``, the privileged ``AvoidanceController(plan_route=True)``, going straight, detection) on
held-out seeds ``10000..``; :func:`auvbench.properties.meets_limits` says which bounds it meets.

Those functions take registered names (``auvbench.blind.fly`` resolves one with ``auvbench.scenarios.get`` and
hands the name to ``AUVVectorEnv``; ``controller_episodes`` calls ``gymnasium.make`` on its ``gym_id``), so each
candidate is registered for the duration of its measurement, in this process only (:func:`temporarily_registered`):
added to the registry's lookup table under a name of its own (``RandomStaticCandA-v4``, ...) and to gymnasium's
registry with the same entry points and kwargs as ``auvbench.registration`` gives the shipped ids; both entries
are removed afterwards. No file of the library changes. Before measuring, the script checks that both paths (the
single env of the controller and the batched env of the blind routes) run the candidate object itself, and prints
the walls, plugs and movers of a held-out layout. A candidate is not one of the registry's tested families, so its
single-env layouts are built with the spec checks on (a refused layout raises).
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import math
import shlex
import sys
import time
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

import auvbench  # noqa: F401  (registers the shipped ids)
from auvbench.properties import LIMITS, measure, meets_limits
from auvbench.scenarios import TEST_SEEDS, TRAIN_SEEDS, Scenario, get, registry
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig

BASES = {"static": "RandomStatic-v3", "dynamic": "RandomDynamic-v3"}
DT = 0.5  # s per step (every barrier layout)
WALL_RADIUS_MIN = 4.9  # wall obstacles have radius 5-7 m, plugs 3-4 m, movers 1.5-2.5 m
CANDIDATE_VERSION = 4

# v3 (registry._V3_LAYOUT): walls at 55-60 m, then every 60-66 m (mean x 57.5, 120.5, 183.5), the target at
# 222-232 m (about 43.5 m past the last wall), arena x up to 250 m (18 m past the farthest target), 500 steps.
# A route of about hypot(227, 40) = 230 m takes 307 steps at 1.5 m/s: the limit is 1.63x that.
_TWO_WALLS_NEAR = {
    "n_barriers": 2,
    "target_x": (159.0, 169.0),  # v3's less one mean spacing (63 m): the run past the last wall stays ~43.5 m
    "arena": (-10.0, 187.0, -32.0, 32.0),  # v3's x_max less 63 m: still 18 m past the farthest target
    # 500 x 164/227 = 361; a route of about hypot(164, 40) = 169 m takes 225 steps: 360 is 1.6x that (v3: 1.63x)
    "max_episode_steps": 360,
}
CANDIDATES: dict[str, dict[str, Any]] = {
    "a": _TWO_WALLS_NEAR,
    "b": {"n_barriers": 2},  # v3's target, arena and 500 steps: a free run of about 107 m past the last wall
    "c": {**_TWO_WALLS_NEAR, "gap_shift": 32.0},  # (a) with gaps up to 32 m across from the last (v3: 24 m)
    "d": {"gap_width": (14.0, 17.0)},  # v3's three walls, gaps 14-17 m wide (v3: 10-13 m)
    # Added after the screen of (a)-(d), where every one failed only the blind bound (<= 5%):
    "e": {**_TWO_WALLS_NEAR, "gap_shift": 48.0},  # (a) with the second gap drawn all but independently of the first
    "f": {"gap_width": (14.0, 17.0), "gap_shift": 32.0},  # (d) with gaps up to 32 m across from the last
    "g": {"gap_width": (12.0, 15.0)},  # v3's three walls, gaps 2 m wider (v3: 10-13 m)
    "v3": {},  # the registered family itself, through the same path (a control of the mechanism)
}


def candidate(base: str, label: str) -> Scenario:
    """The candidate ``label`` built on the v3 scenario ``base`` ("static" or "dynamic"); raises ValueError when
    the layout family refuses the fields (``BarrierLayoutConfig.__post_init__``, ``max_wall_obstacles``)."""
    v3 = get(BASES[base])
    assert isinstance(v3.random, BarrierLayoutConfig)
    fields = CANDIDATES[label]
    config = replace(v3.random, **fields)
    config.n_obstacles  # noqa: B018  (max_wall_obstacles: refuses a wall that could need too many obstacles)
    changed = ", ".join(f"{k}={v}" for k, v in fields.items()) or "none"
    return replace(
        v3,
        name=f"{v3.name}Cand{label.upper()}",
        version=CANDIDATE_VERSION,
        description=f"{v3.versioned_name} with {changed} (a v4 candidate, unregistered)",
        random=config,
    )


@contextlib.contextmanager
def temporarily_registered(scenario: Scenario) -> Iterator[str]:
    """``scenario`` in the registry's lookup (``auvbench.scenarios.get``) and in gymnasium's registry, as
    ``auvbench.registration.register_envs`` registers a shipped one, while the block runs; yields its name."""
    name, gym_id = scenario.versioned_name, scenario.gym_id
    if name in registry._BY_VERSIONED_NAME or gym_id in gym.registry:
        raise RuntimeError(f"{gym_id} is already registered")
    registry._BY_VERSIONED_NAME[name] = scenario
    gym.register(
        id=gym_id,
        entry_point="auvbench.env:AUVEnv",
        vector_entry_point="auvbench.vector_env:AUVVectorEnv",
        kwargs={"scenario": name},
        max_episode_steps=scenario.max_episode_steps,
    )
    try:
        yield name
    finally:
        del registry._BY_VERSIONED_NAME[name]
        del gym.registry[gym_id]


def describe_layout(spec: Any) -> str:
    """Walls (mean x, gap centre and width), plugs and movers of one layout."""
    obstacles = spec.obstacles
    walls = sorted(
        (o for o in obstacles if o.radius >= WALL_RADIUS_MIN and not o.is_moving), key=lambda o: o.position[0]
    )
    groups: list[list[Any]] = []
    for o in walls:
        if groups and o.position[0] - groups[-1][-1].position[0] < 10.0:
            groups[-1].append(o)
        else:
            groups.append([o])
    parts = []
    for group in groups:
        ordered = sorted(group, key=lambda o: o.position[1])
        # the gap: the widest free space between neighbouring collision circles
        free = [
            (b.position[1] - a.position[1] - spec.collision_radius(a) - spec.collision_radius(b), a, b)
            for a, b in itertools.pairwise(ordered)
        ]
        width, a, b = max(free, key=lambda f: f[0])
        centre = 0.5 * (a.position[1] + spec.collision_radius(a) + b.position[1] - spec.collision_radius(b))
        x = float(np.mean([o.position[0] for o in group]))
        parts.append(f"x {x:.1f} ({len(group)} obstacles, gap {width:.1f} m at y {centre:+.1f})")
    plugs = [o for o in obstacles if o.radius < WALL_RADIUS_MIN and not o.is_moving]
    movers = [o for o in obstacles if o.is_moving]
    return (
        f"{len(obstacles)} obstacles: {len(groups)} walls [{'; '.join(parts)}], {len(plugs)} plugs at x "
        f"{', '.join(f'{o.position[0]:.1f}' for o in plugs)}, {len(movers)} movers; start "
        f"({spec.start[0]:.1f}, {spec.start[1]:+.1f}), target ({spec.target[0]:.1f}, {spec.target[1]:+.1f}), "
        f"{spec.max_episode_steps} steps, arena x <= {spec.arena.x_max:g}"
    )


def check_wiring(scenario: Scenario, name: str, seed: int) -> str:
    """Both paths the properties take run ``scenario`` itself: the single env (``gymnasium.make``, the
    controller's) and the batched env (``AUVVectorEnv``, the blind routes'); the layout of ``seed`` described."""
    from gymnasium.vector import AutoresetMode

    from auvbench.vector_env import AUVVectorEnv

    env = gym.make(get(name).gym_id)
    env.reset(seed=seed)
    single = env.unwrapped
    assert single.scenario is scenario, "gymnasium.make did not build the candidate"
    assert env.spec is not None and env.spec.max_episode_steps == scenario.max_episode_steps
    layout = single.layout
    env.close()
    batched = AUVVectorEnv(1, get(name).versioned_name, autoreset_mode=AutoresetMode.DISABLED)
    batched.reset(seed=[seed])
    assert batched.scenario is scenario, "AUVVectorEnv did not build the candidate"
    count = int(batched._static["mask"][0].sum())
    assert count == len(layout.obstacles), (count, len(layout.obstacles))
    assert np.allclose(batched._static["target"][0], layout.target)
    assert batched.max_episode_steps == scenario.max_episode_steps
    batched.close()
    return describe_layout(layout)


def route_steps(scenario: Scenario) -> str:
    """The step limit against a rough route length (start to farthest target, 40 m across) at cruise speed."""
    config = scenario.random
    assert isinstance(config, BarrierLayoutConfig)
    length = math.hypot(config.target_x[1] - config.start_x, 40.0)
    steps = length / config.cruise_speed / DT
    return f"{config.max_episode_steps} steps = {config.max_episode_steps / steps:.2f}x a {length:.0f} m route"


def summary_line(label: str, scenario: Scenario, measured: dict[str, Any], fields: dict[str, Any]) -> str:
    meets = meets_limits(measured)
    failed = [k for k, ok in meets.items() if not ok]
    blind = measured["blind_route"]
    changed = " ".join(f"{k}={v}" for k, v in fields.items()) or "(v3 unchanged)"
    return (
        f"RESULT {label:<10} {scenario.versioned_name:<24} | {changed} | blind {blind['name']!r} train "
        f"{blind['train_success']:.3f} test {blind['test_success']:.3f} | controller {measured['controller']:.3f} | "
        f"straight {measured['straight_collides']:.3f} | detection {measured['detection']:.3f} | "
        f"{'MEETS ALL' if not failed else 'FAILS ' + ','.join(failed)} | train {measured['n_train_seeds']} "
        f"test {measured['n_test_seeds']} | {measured['seconds']:.1f} s"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Measure the SPEC §5 task properties (blind route, privileged controller, straight line, "
        "detection) of less dense v4 candidates of the v3 barrier scenarios, unregistered, in this process only.",
        epilog="candidates: " + "; ".join(f"{k}: {v or 'v3 unchanged'}" for k, v in CANDIDATES.items()),
    )
    parser.add_argument("--candidates", nargs="+", choices=sorted(CANDIDATES), default=["a", "b", "c", "d"])
    parser.add_argument("--base", nargs="+", choices=sorted(BASES), default=["static"], help="v3 scenario(s) to vary")
    parser.add_argument("--train-seeds", type=int, default=500, help="training seeds 0..N-1 to choose the blind route")
    parser.add_argument("--test-seeds", type=int, default=len(TEST_SEEDS), help="held-out seeds 10000.. (1000)")
    parser.add_argument(
        "--time-controller",
        type=int,
        metavar="N",
        help="only time the controller on N held-out seeds per candidate and estimate the full run",
    )
    args = parser.parse_args(argv)
    if not 1 <= args.train_seeds <= len(TRAIN_SEEDS):
        parser.error(f"--train-seeds must be in [1, {len(TRAIN_SEEDS)}]")
    if not 1 <= args.test_seeds <= len(TEST_SEEDS):
        parser.error(f"--test-seeds must be in [1, {len(TEST_SEEDS)}]")
    print("$ " + shlex.join(["python", *sys.argv]) if argv is None else f"$ main({argv})", flush=True)
    print(f"limits: {LIMITS}; test seeds 10000..{10000 + args.test_seeds - 1}, train seeds 0..{args.train_seeds - 1}")
    train, test = TRAIN_SEEDS[: args.train_seeds], TEST_SEEDS[: args.test_seeds]
    results = []
    for base in args.base:
        for label in args.candidates:
            tag = f"{base}-{label}"
            try:
                scenario = candidate(base, label)
            except ValueError as error:
                print(f"RESULT {tag:<10} REFUSED by BarrierLayoutConfig: {error}", flush=True)
                continue
            with temporarily_registered(scenario) as name:
                try:
                    wiring = check_wiring(scenario, name, TEST_SEEDS[0])
                except ValueError as error:  # a spec check refused the layout
                    print(f"RESULT {tag:<10} REFUSED: layout {TEST_SEEDS[0]}: {error}", flush=True)
                    continue
                print(f"{tag}: {scenario.description}; {route_steps(scenario)}", flush=True)
                print(f"{tag}: layout {TEST_SEEDS[0]} (single and batched env agree): {wiring}", flush=True)
                if args.time_controller:
                    from auvbench.properties import controller_episodes

                    started = time.perf_counter()
                    episodes = controller_episodes(name, TEST_SEEDS[: args.time_controller])
                    per = (time.perf_counter() - started) / args.time_controller
                    print(
                        f"TIMING {tag}: controller {per:.2f} s/episode (success {episodes['success'].mean():.2f} on "
                        f"{args.time_controller}): about {per * args.test_seeds / 60:.1f} min for {args.test_seeds}",
                        flush=True,
                    )
                    continue
                measured = measure(name, test, train)
            line = summary_line(tag, scenario, measured, CANDIDATES[label])
            results.append(line)
            print(line, flush=True)
    if len(results) > 1:
        print("\n".join(["summary:", *results]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
