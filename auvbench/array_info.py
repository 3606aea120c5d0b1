"""The env's info as flat keys and fixed-shape numpy arrays: ``info_format="arrays"`` (docs/architecture.md).

The default info (``info_format="python"``) is plain Python and nests the reward terms, the cheapest to build
(numpy arrays would add about a fifth to a step). Vector envs that stack infos key by key need more: gymnasium's
``SyncVectorEnv``/``AsyncVectorEnv`` stack numpy arrays of one shape, and TorchRL's ``GymEnv(id, num_envs=n)``
registers every info key as a tensor, which refuses tuples, lists, nested dicts and keys that come and go. So
in this format:

* ``position`` is a ``(2,)`` array; ``heading``, ``speed``, ``rudder``, the flags and ``layout_seed`` stay scalars;
* the per-obstacle values are padded to the scenario's largest layout (``slots`` obstacles): ``obstacle_positions``
  ``(slots, 2)`` and ``obstacle_distances`` ``(slots,)`` with NaN, ``detected`` and ``in_unsafe_zone`` with False;
* the reward terms are flat keys ``reward_<name>`` (``reward_target``, ``reward_obstacle``, ...);
* ``min_distance`` and ``min_clearance`` (NaN-padded) are in every info, the running minima of the episode so far,
  so the keys never change; on the last step they are the episode's, as in the default format.

The native batched env gives the same keys with a batch axis (:meth:`auvbench.vector_env.AUVVectorEnv` with the
same kwarg). No value of the env changes: only its info is shaped differently. One consequence of the NaN
padding: gymnasium's ``check_env`` compares two infos with ``==``, for which NaN never equals NaN, so its
determinism check fails on this format where a layout has fewer obstacles than slots; check the env in the
default format (the same env, the same values).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from auvbench.world import World

INFO_FORMATS = ("python", "arrays")
"""The values of the env kwarg ``info_format``."""
REWARD_PREFIX = "reward_"
"""Prefix of the flat reward-term keys of the ``arrays`` format."""


def check_info_format(info_format: str) -> str:
    """``info_format`` if it is one of :data:`INFO_FORMATS`, else ValueError naming it."""
    if info_format not in INFO_FORMATS:
        raise ValueError(f"info_format must be one of {list(INFO_FORMATS)}, got {info_format!r}")
    return info_format


def padded(values: list, slots: int, fill: Any, dtype: type, shape: tuple[int, ...] = ()) -> np.ndarray:
    """``values`` (one per obstacle, each of ``shape``) as an array of ``slots`` rows, the rest ``fill``."""
    out = np.full((slots, *shape), fill, dtype=dtype)
    if values:
        out[: len(values)] = values
    return out


def array_info(info: dict[str, Any], world: World, slots: int) -> dict[str, Any]:
    """The ``arrays`` form of a default-format ``info`` of ``world``'s state, padded to ``slots`` obstacles."""
    minima = padded(world.min_distances, slots, np.nan, float)
    radii = padded([o.radius for o in world.layout.obstacles], slots, np.nan, float)
    out = {
        "position": np.asarray(info["position"], dtype=float),
        "heading": info["heading"],
        "speed": info["speed"],
        "rudder": info["rudder"],
        "obstacle_positions": padded(info["obstacle_positions"], slots, np.nan, float, (2,)),
        "obstacle_distances": padded(info["obstacle_distances"], slots, np.nan, float),
        "detected": padded(info["detected"], slots, False, bool),
        "in_unsafe_zone": padded(info["in_unsafe_zone"], slots, False, bool),
        "is_success": info["is_success"],
        "collision": info["collision"],
        "out_of_bounds": info["out_of_bounds"],
        "unsafe": info["unsafe"],
        "layout_seed": info["layout_seed"],
    }
    for name, value in info["reward_terms"].items():
        out[REWARD_PREFIX + name] = value
    out["min_distance"] = minima
    out["min_clearance"] = minima - radii
    return out
