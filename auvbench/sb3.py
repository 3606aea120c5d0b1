"""Stable-Baselines3 on the native batched env: :func:`make_vec_env` (one process, arrays over the batch).

``make_vec_env("auvbench/RandomStatic-v1", 16, seed=0)`` is an SB3 ``VecEnv`` over
:class:`auvbench.vector_env.AUVVectorEnv`, a drop-in for SB3's ``make_vec_env`` of ``gym.make`` envs wrapped in
``Monitor(env, info_keywords=("is_success", "layout_seed"))``:

* **Steps** as SB3's ``DummyVecEnv``: an env whose episode ended (terminated or truncated by the registered
  ``max_episode_steps``) is reset in the same step; its returned observation is the new episode's first one, the
  last one is ``info["terminal_observation"]``, and ``info["TimeLimit.truncated"]`` says a time limit cut it.
  Sub-env ``i`` gives the same observations, rewards and ends as the ``i``-th env of such a ``DummyVecEnv`` (to
  the batched env's 1e-9; ``tests/test_sb3_vec_env.py`` compares them step by step).
* **Seeding** as SB3's: ``seed`` (or ``venv.seed(s)``) seeds sub-env ``i`` with ``s + i`` at the next reset;
  later resets (autoresets) draw from each sub-env's own generator, like a single env reset without a seed.
  Random scenarios take the layout from that seed, as ``AUVEnv.reset`` does.
* **Infos** (one dict per sub-env, every step): ``is_success``, ``collision``, ``out_of_bounds``, ``unsafe``,
  ``layout_seed``; where an episode ended also ``terminal_observation``, ``TimeLimit.truncated``,
  ``min_distance`` and ``min_clearance`` and the Monitor record ``episode = {"r", "l", "t", "is_success",
  "layout_seed"}`` (return rounded to 6 decimals, length, seconds since the env was made), as SB3's ``Monitor``
  with those ``info_keywords`` writes it. SB3's algorithms log ``rollout/ep_rew_mean`` and the success rate from
  them; ``VecMonitor`` may wrap it too; ``env_is_wrapped(Monitor)`` is true. The batched env's other arrays
  (positions, distances, reward terms) are its :attr:`AUVBatchVecEnv.batch`'s.
* ``monitor_file`` writes the records as one Monitor CSV (SB3's ``ResultsWriter``, the format
  ``python -m auvbench.evaluate --logs`` reads), the episodes of every sub-env in the order they end, as
  ``VecMonitor`` does.

Needs the ``train`` extra (Stable-Baselines3).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from auvbench.extras import require_extra

require_extra("train", "auvbench.sb3")

from stable_baselines3.common.monitor import Monitor, ResultsWriter  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv  # noqa: E402
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn  # noqa: E402

MONITOR_KEYWORDS = ("is_success", "layout_seed")
"""The info keys each episode record (and the Monitor CSV) carries, as ``baselines.train``'s ``Monitor``."""
FLAG_KEYS = ("is_success", "collision", "out_of_bounds", "unsafe")
"""The batched env's per-env flags that every sub-env's info carries."""


def make_vec_env(
    env_id: str,
    n_envs: int,
    seed: int | None = None,
    *,
    monitor_file: str | None = None,
    override_existing: bool = True,
    **env_kwargs: Any,
) -> AUVBatchVecEnv:
    """An SB3 ``VecEnv`` of ``n_envs`` sub-envs of ``env_id`` on the native batched env (see the module).

    :param env_id: a registered auvbench id (``auvbench/SingleObstacle-v0``; the ``auvbench:`` prefix is accepted).
    :param seed: seeds sub-env ``i`` with ``seed + i`` at the first reset (None: fresh entropy).
    :param monitor_file: write the episode records to this Monitor CSV, named as SB3's ``Monitor`` names it
        (``.monitor.csv`` appended unless the name ends in ``monitor.csv``); None: records in the infos only.
    :param override_existing: start ``monitor_file`` anew (False: append to it, as a resumed run does).
    :param env_kwargs: the env's keyword arguments (``observation="oracle"``, ...), and the batched env's
        ``num_threads`` (threads for its compiled loops; the same floats on any count).
    """
    venv = AUVBatchVecEnv(env_id, n_envs, monitor_file=monitor_file, override_existing=override_existing, **env_kwargs)
    if seed is not None:
        venv.seed(seed)
    return venv


class AUVBatchVecEnv(VecEnv):
    """SB3's ``VecEnv`` interface over one :class:`~auvbench.vector_env.AUVVectorEnv` (made by :func:`make_vec_env`)."""

    def __init__(
        self,
        env_id: str,
        n_envs: int,
        *,
        monitor_file: str | None = None,
        override_existing: bool = True,
        **env_kwargs: Any,
    ) -> None:
        if "autoreset_mode" in env_kwargs or "vectorization_mode" in env_kwargs:
            raise ValueError("make_vec_env: the VecEnv sets autoreset_mode and vectorization_mode (it resets itself)")
        self.env_id = env_id
        self.batch = gym.make_vec(
            env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", autoreset_mode="Disabled", **env_kwargs
        )
        single = self.batch.unwrapped
        super().__init__(n_envs, single.single_observation_space, single.single_action_space)
        self._actions: np.ndarray | None = None
        self._returns = np.zeros(n_envs)
        self._lengths = np.zeros(n_envs, dtype=np.int64)
        self._t_start = time.time()
        self._writer: ResultsWriter | None = None
        if monitor_file is not None:
            header = {"t_start": self._t_start, "env_id": env_id}
            self._writer = ResultsWriter(
                monitor_file, header=header, extra_keys=MONITOR_KEYWORDS, override_existing=override_existing
            )

    # SB3's VecEnv ------------------------------------------------------------------------------------------

    def reset(self) -> VecEnvObs:
        """Reset every sub-env with the seeds and options set by ``seed``/``set_options`` (then forgotten)."""
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        observations, info = self.batch.reset(seed=seeds, options=self._batch_options())
        self._reset_seeds()
        self._reset_options()
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self.reset_infos = self._flag_infos(info)
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self) -> VecEnvStepReturn:
        observations, rewards, terminated, truncated, info = self.batch.step(self._actions)
        self._returns += rewards  # float64, summed in step order as Monitor sums its list
        self._lengths += 1
        infos = self._flag_infos(info)
        dones = terminated | truncated
        if dones.any():
            ended = np.flatnonzero(dones)
            for i in ended:
                record = infos[i]
                record["terminal_observation"] = observations[i]
                record["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                record["min_distance"] = info["min_distance"][i][np.isfinite(info["min_distance"][i])]
                record["min_clearance"] = info["min_clearance"][i][np.isfinite(info["min_clearance"][i])]
                episode = {"r": round(float(self._returns[i]), 6), "l": int(self._lengths[i])}
                episode["t"] = round(time.time() - self._t_start, 6)
                for key in MONITOR_KEYWORDS:
                    episode[key] = record[key]
                record["episode"] = episode
                if self._writer is not None:
                    self._writer.write_row(episode)
            self._returns[ended] = 0.0
            self._lengths[ended] = 0
            observations, _ = self.batch.reset(options={"reset_mask": dones})
        return observations, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.batch.close()
        if self._writer is not None:
            self._writer.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The batched env's attribute, once per index (its sub-envs share one object)."""
        value = getattr(self.batch.unwrapped, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the batched env (for every index at once: the sub-envs are one object)."""
        setattr(self.batch.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list:
        """Not available per sub-env: the sub-envs are rows of one batched env (call ``venv.batch``'s methods)."""
        raise NotImplementedError(
            f"AUVBatchVecEnv.env_method({method_name!r}): the sub-envs are rows of one batched env; "
            "call the method on venv.batch"
        )

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        """True for SB3's ``Monitor`` (the infos carry its episode records), else False."""
        return [wrapper_class is Monitor for _ in self._get_indices(indices)]

    # Helpers -----------------------------------------------------------------------------------------------

    def _batch_options(self) -> dict[str, Any] | None:
        """``set_options``'s per-env dicts as the batched env's options (only ``layout_seed`` is per env)."""
        if not any(self._options):
            return None
        keys = set().union(*self._options)
        if keys != {"layout_seed"} or not all(self._options):
            raise ValueError(f"AUVBatchVecEnv: options must give every env a layout_seed, got {self._options}")
        return {"layout_seed": [int(options["layout_seed"]) for options in self._options]}

    def _flag_infos(self, info: dict[str, Any]) -> list[dict[str, Any]]:
        """One dict per sub-env with the batched env's flags and layout seed as Python values."""
        columns: Sequence[list] = [info[key].tolist() for key in (*FLAG_KEYS, "layout_seed")]
        names = (*FLAG_KEYS, "layout_seed")
        return [dict(zip(names, row)) for row in zip(*columns)]
