"""Hyperparameters as data: ``baselines/configs/<algo>.yml`` (SPEC §8).

The layout is RL Baselines3 Zoo's: one YAML mapping per algorithm keyed by env id, each value the
keyword arguments of the algorithm plus ``policy`` and ``n_timesteps``. A ``default:`` block applies to
ids without their own block; the scenario blocks reuse it with a YAML merge key (``<<: *default``),
so rl-zoo3 reads every block fully resolved. Files are read with ``yaml.safe_load``; nothing is
``eval``-ed: ``policy_kwargs`` is a mapping, not a Python string.
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import yaml

from baselines.algorithms import get_algorithm
from baselines.zoo import ZOO_SETTINGS

CONFIG_DIR = Path(__file__).parent / "configs"
ZOO_KEYS = {"policy", "n_timesteps", "monitor_kwargs", "callback", "n_envs"}
"""Keys of an rl-zoo3 block that are not constructor arguments of the algorithm."""
ZOO_ONLY_KEYS = {"monitor_kwargs", "replay_buffer_class", "callback"}
"""Keys only rl-zoo3 reads: ``baselines.train`` builds its own Monitor, and its PER and ERE classes their own
buffer and training step (``baselines.zoo``), so these are checked and left out of the resolved block (and of a
run's ``config.yml``)."""
MONITOR_INFO_KEYWORDS = ["is_success", "layout_seed"]
"""The ``info`` keys a Monitor CSV records: success for the evaluator's ``--logs``, the layout of each episode."""
N_ENVS_METHODS = {"et-ppo"}
"""Methods whose config may set ``n_envs`` (envs stepped together; ``baselines.train`` steps them as
``auvbench.sb3.make_vec_env``, rl-zoo3 as its own vector env). Without the key a run steps one ``gym.make`` env,
as the reference runs do; the PER and ERE buffers hold one env's transitions."""
RESERVED_KEYS = {"seed", "device", "verbose"}
"""Constructor arguments that every run sets itself (from --seed; CPU; quiet)."""


def load_hyperparameters(algo: str, scenario: str, config_dir: Path = CONFIG_DIR) -> dict[str, Any]:
    """The hyperparameter block of ``scenario`` in ``<config_dir>/<algo>.yml``, else its ``default`` block.

    Every key is checked against the algorithm's constructor; YAML lists become tuples where SB3 needs
    them (``train_freq``).
    """
    path = config_dir / f"{algo}.yml"
    cls = get_algorithm(algo)
    with path.open(encoding="utf-8") as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or "default" not in document:
        raise ValueError(f"{path}: needs a top-level mapping with a 'default' block")
    block = document.get(scenario, document["default"])
    if not isinstance(block, dict):
        raise ValueError(f"{path}: block {scenario!r} must be a mapping, got {type(block).__name__}")
    accepted = constructor_arguments(cls) | ZOO_KEYS
    for key, value in block.items():
        if key in RESERVED_KEYS:
            raise ValueError(f"{path}: block {scenario!r}: {key!r} is set by baselines.train, not by a config")
        if key not in accepted:
            raise ValueError(f"{path}: block {scenario!r}: unknown hyperparameter {key!r} for {cls.__name__}")
        if isinstance(value, str) and _is_number(value):
            raise ValueError(
                f"{path}: block {scenario!r}: {key} = {value!r} is read as a string by YAML 1.1; "
                "write it with a decimal point and a signed exponent, e.g. 3.0e-4"
            )
    for key in ("policy", "n_timesteps"):
        if key not in block:
            raise ValueError(f"{path}: block {scenario!r}: missing {key!r}")
    if "monitor_kwargs" in block:
        check_monitor_kwargs(block["monitor_kwargs"], f"{path}: block {scenario!r}")
    check_zoo_settings(algo, block, f"{path}: block {scenario!r}")
    if "n_envs" in block:
        n_envs = block["n_envs"]
        if algo not in N_ENVS_METHODS:
            raise ValueError(f"{path}: block {scenario!r}: n_envs is for {sorted(N_ENVS_METHODS)} only, not {algo}")
        if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
            raise ValueError(f"{path}: block {scenario!r}: n_envs must be an integer >= 1, got {n_envs!r}")
    resolved = {key: value for key, value in block.items() if key not in ZOO_ONLY_KEYS}
    if isinstance(resolved.get("train_freq"), list):
        resolved["train_freq"] = tuple(resolved["train_freq"])
    return resolved


def check_monitor_kwargs(monitor_kwargs: Any, where: str) -> None:
    """rl-zoo3's ``monitor_kwargs`` as this project writes them: a mapping (not a string for rl-zoo3 to eval)
    with ``info_keywords`` listing ``MONITOR_INFO_KEYWORDS`` and ``reset_keywords: []`` (SB3's Monitor adds the
    two, so both must be lists when YAML gives lists)."""
    expected = {"reset_keywords": [], "info_keywords": MONITOR_INFO_KEYWORDS}
    if monitor_kwargs != expected:
        raise ValueError(f"{where}: monitor_kwargs must be {expected}, got {monitor_kwargs!r}")


def check_zoo_settings(algo: str, block: dict[str, Any], where: str) -> None:
    """rl-zoo3's ``replay_buffer_class`` and ``callback`` exactly as ``baselines.zoo.ZOO_SETTINGS`` gives them for
    ``algo`` (both or neither; compared as text: nothing is evaluated or imported here)."""
    expected = ZOO_SETTINGS.get(algo, {})
    given = {key: block[key] for key in ("replay_buffer_class", "callback") if key in block}
    if given and given != expected:
        if not expected:
            raise ValueError(f"{where}: {algo} trains with rl-zoo3's own classes; remove {sorted(given)}")
        raise ValueError(f"{where}: rl-zoo3 settings of {algo} must be {expected}, got {given}")


def constructor_arguments(cls: type) -> set[str]:
    """Names of the keyword arguments that ``cls`` and its bases take (subclasses may forward **kwargs)."""
    names: set[str] = set()
    for klass in cls.__mro__:
        if "__init__" in vars(klass):
            names |= set(inspect.signature(klass.__init__).parameters)
    return names - {"self", "env", "args", "kwargs", "_init_setup_model"}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def split_hyperparameters(hyperparameters: dict[str, Any]) -> tuple[str, int, dict[str, Any]]:
    """(policy, n_timesteps, the remaining constructor kwargs) of a resolved block (``n_envs`` is not one: see
    :func:`n_envs_of`)."""
    kwargs = dict(hyperparameters)
    policy = kwargs.pop("policy")
    n_timesteps = int(kwargs.pop("n_timesteps"))
    kwargs.pop("n_envs", None)
    return policy, n_timesteps, kwargs


def n_envs_of(hyperparameters: dict[str, Any]) -> int:
    """The envs a run steps together: the block's ``n_envs``, 1 without it."""
    return int(hyperparameters.get("n_envs", 1))
