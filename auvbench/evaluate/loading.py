"""Safe loading of Stable-Baselines3 agent zips (SPEC §9: submitted agents are untrusted).

SB3's ``load`` unpickles the ``:serialized:`` fields of the zip's ``data`` member with cloudpickle,
so a crafted ``agent.zip`` runs arbitrary code. This module never unpickles anything:

* the ``data`` member is parsed with ``json``; every ``:serialized:`` payload is left undecoded. Only
  the plain JSON fields and the plain-text companions SB3 writes next to each payload (``_shape``,
  ``low``, ``high`` of the spaces, the first-level items of a pickled ``policy_kwargs``, the
  ``__init__`` repr of a pickled class) are read;
* ``policy.pth`` goes through ``torch.load(..., weights_only=True)``, which only builds tensors and
  plain containers and refuses any other pickle global;
* the network is rebuilt from an allow-list: the SAC actor of ``MlpPolicy`` (deterministic action
  ``tanh(mu)``, rescaled to the action space as SB3 does) and the PPO ``MlpPolicy`` (the Gaussian
  mean, clipped to the action space). Layer sizes come from the tensor shapes, the activation from
  ``policy_kwargs`` (allow-listed by name) or the algorithm's default.

The algorithm is inferred from the state-dict keys (``actor.mu.weight`` is SAC's actor head,
``action_net.weight`` with ``mlp_extractor.policy_net.*`` PPO's) and cross-checked against keys that
only that algorithm saves in ``data`` (SAC: ``ent_coef``, ``target_entropy``; PPO: ``clip_range``,
``n_epochs``). A SAC variant is named by its replay buffer class (``SAC_VARIANT_BUFFERS``).

Loading is bounded before anything is decompressed or allocated (SPEC §9): at most ``MAX_MEMBERS``
members, each at most ``MAX_MEMBER_BYTES`` and all together at most ``MAX_UNCOMPRESSED_BYTES`` uncompressed
(declared sizes, which :mod:`zipfile` enforces while reading); ``policy.pth`` is itself a zip (torch's
format) and its members are held to the same total, stored uncompressed as ``torch.save`` writes them,
with ``data.pkl`` at most ``MAX_PICKLE_BYTES``. Every tensor must be a dense, contiguous float32 CPU tensor
whose storage holds its claimed shape (a stride-0 tensor claiming 20000 x 20000 weights over one float is
refused), finite, and all of them together at most ``MAX_PARAMETERS`` values. A declared space shape (``_shape``
in ``data``) is a list of ``SPACE_RANK`` ints >= 1 holding at most ``MAX_VALUES_PER_ROW`` values (also the ONNX
checks' limit per observation) before any space or array of that shape is built (:func:`checked_shape`).

Anything that does not fit raises :class:`AgentLoadError` naming the zip and the member or field and why;
no other exception leaves :func:`load_agent` for a malformed file. ``trust=True`` uses SB3's own ``load``
instead, for a user's own files.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import reprlib
import warnings
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

ALGO_FAMILIES = {"ppo": "ppo", "sac": "sac", "sac-per": "sac", "sac-ere": "sac"}
"""Accepted ``--algo`` names and the policy family each one loads as."""

SAC_VARIANT_BUFFERS = {"PrioritizedReplayBuffer": "sac-per", "EREReplayBuffer": "sac-ere"}
"""Replay buffer class names (read from the zip's ``replay_buffer_class`` repr) that name a SAC variant."""

MAX_MEMBERS = 64
"""Members of the agent zip, and of the ``policy.pth`` archive inside it."""
MAX_MEMBER_BYTES = 32 * 2**20
"""Uncompressed size of any one member of the agent zip."""
MAX_UNCOMPRESSED_BYTES = 64 * 2**20
"""Uncompressed size of all members of the agent zip together, and of the ``policy.pth`` archive's members."""
MAX_DATA_BYTES = 4 * 2**20
"""Uncompressed size of the ``data`` member (SB3's JSON: a few KB)."""
MAX_PICKLE_BYTES = 2**20
"""Uncompressed size of ``policy.pth``'s ``data.pkl`` (the state dict's structure, not its weights)."""
MAX_PARAMETERS = 2_000_000
"""Values in all tensors of ``policy.pth`` together (actor and critics: the reference SAC holds 0.2M)."""
MAX_TENSORS = 256
"""Tensors in ``policy.pth`` (and stored in an ONNX graph)."""
MAX_VALUES_PER_ROW = 65_536
"""Values of a declared observation or action, and of any intermediate tensor of an ONNX graph, per observation of
the batch (a 256-wide MLP needs 256; the project's largest observation holds 364)."""
SPACE_RANK = 1
"""Rank of the Box spaces a zip may declare: the rebuilt actors and the ONNX interface take flat vectors (their
size is bounded by :data:`MAX_VALUES_PER_ROW`, :func:`checked_shape`)."""
ONNX_SUFFIX = ".onnx"
"""Agent files named ``*.onnx`` (any case) are ONNX models (:mod:`auvbench.evaluate.onnx_agent`), others SB3 zips."""
_LOAD_ERRORS = (
    ValueError, TypeError, KeyError, IndexError, AttributeError, OverflowError, RecursionError, RuntimeError,
    NotImplementedError, EOFError, OSError, zipfile.BadZipFile, zlib.error,
)  # fmt: skip
"""What a malformed file can raise from the standard library, json or torch; each becomes an AgentLoadError."""
_SB3_POLICY_CLASSES = {
    "sac": ("stable_baselines3.sac.policies", "SACPolicy"),
    "ppo": ("stable_baselines3.common.policies", "ActorCriticPolicy"),
}
"""The ``policy_class`` (module, class) SB3 writes for each family's ``MlpPolicy``."""

_ACTIVATIONS = {
    "ReLU": "ReLU",
    "Tanh": "Tanh",
    "ELU": "ELU",
    "LeakyReLU": "LeakyReLU",
    "SiLU": "SiLU",
    "GELU": "GELU",
}
_DEFAULT_ACTIVATION = {"sac": "ReLU", "ppo": "Tanh"}
_FLATTEN_EXTRACTOR = "<class 'stable_baselines3.common.torch_layers.FlattenExtractor'>"
# policy_kwargs that do not change the deterministic forward pass of an MLP policy.
_INERT_POLICY_KWARGS = {
    "log_std_init",
    "ortho_init",
    "optimizer_class",
    "optimizer_kwargs",
    "n_critics",
    "share_features_extractor",
    "normalize_images",
    "full_std",
    "use_expln",
    "clip_mean",
}
_DATA_KEYS = {"sac": ("ent_coef", "target_entropy"), "ppo": ("clip_range", "n_epochs")}


class AgentLoadError(ValueError):
    """The agent zip was refused; the message says which part and why."""


@dataclass(frozen=True)
class LoadedAgent:
    """An agent ready to act.

    Attributes:
        path: the file it came from.
        sha256: hex digest of the file.
        algo: ``ppo``, ``sac`` or a SAC variant (``ALGO_FAMILIES``); None for an ONNX model that does not say.
        policy: deterministic ``obs -> action``; also accepts a batch ``(B, *obs_shape)``.
        format: ``sb3-zip`` or ``onnx`` (:mod:`auvbench.evaluate.onnx_agent`).
    """

    path: str
    sha256: str
    algo: str | None
    policy: Callable[[np.ndarray], np.ndarray]
    format: str = "sb3-zip"


def sha256_file(path: str | Path) -> str:
    """Hex sha256 of a file, read in chunks."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as handle:
        for chunk in iter(lambda: handle.read(2**20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _check_members(archive: zipfile.ZipFile, where: str) -> None:
    """Declared uncompressed sizes of every member, one by one and together, before anything is read."""
    infos = archive.infolist()
    if len(infos) > MAX_MEMBERS:
        raise AgentLoadError(f"{where}: refused: {len(infos)} members, limit {MAX_MEMBERS}")
    total = 0
    for info in infos:
        if info.file_size > MAX_MEMBER_BYTES:
            raise AgentLoadError(
                f"{where}: refused: member '{info.filename}' is {info.file_size} bytes uncompressed, "
                f"limit {MAX_MEMBER_BYTES}"
            )
        total += info.file_size
    if total > MAX_UNCOMPRESSED_BYTES:
        raise AgentLoadError(
            f"{where}: refused: members hold {total} bytes uncompressed, limit {MAX_UNCOMPRESSED_BYTES}"
        )


def _read_member(archive: zipfile.ZipFile, name: str, limit: int, path: Path) -> bytes:
    try:
        info = archive.getinfo(name)
    except KeyError:
        raise AgentLoadError(f"{path}: refused: no '{name}' member, not an SB3 agent zip") from None
    if info.file_size > limit:
        raise AgentLoadError(f"{path}: refused: member '{name}' is {info.file_size} bytes, limit {limit}")
    try:
        with archive.open(info) as member:  # zipfile stops at the declared size and checks the CRC
            return member.read(limit + 1)
    except _LOAD_ERRORS as error:
        raise AgentLoadError(f"{path}: refused: member '{name}' cannot be read: {_one_line(error)}") from None


def _check_torch_archive(raw: bytes, path: Path) -> None:
    """``policy.pth`` is torch's zip format: bounded members, stored uncompressed, a small ``data.pkl``."""
    where = f"{path}: member 'policy.pth'"
    try:
        archive = zipfile.ZipFile(io.BytesIO(raw))
    except _LOAD_ERRORS:
        raise AgentLoadError(
            f"{where}: refused: not torch's zip format (torch.save writes a zip archive)"
        ) from None
    with archive:
        _check_members(archive, where)
        for info in archive.infolist():
            if info.compress_type != zipfile.ZIP_STORED:
                raise AgentLoadError(
                    f"{where}: refused: member '{info.filename}' is compressed; torch.save stores members uncompressed"
                )
            if info.filename.endswith("data.pkl") and info.file_size > MAX_PICKLE_BYTES:
                raise AgentLoadError(
                    f"{where}: refused: member '{info.filename}' is {info.file_size} bytes, limit {MAX_PICKLE_BYTES}"
                )


def _one_line(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text[:300]}" if text else type(error).__name__


def check_tensors(state: dict[Any, Any], path: str | Path = "agent.zip") -> None:
    """Every value of a state dict is a dense, contiguous, finite float32 CPU tensor whose storage holds its
    shape, with at most ``MAX_TENSORS`` tensors and ``MAX_PARAMETERS`` values; AgentLoadError names the tensor."""
    import torch

    where = f"{path}: member 'policy.pth'"
    if len(state) > MAX_TENSORS:
        raise AgentLoadError(f"{where}: refused: {len(state)} tensors, limit {MAX_TENSORS}")
    total = 0
    for key, tensor in state.items():
        if not isinstance(key, str):
            raise AgentLoadError(f"{where}: refused: parameter name {key!r} is not a string")
        if not isinstance(tensor, torch.Tensor):
            raise AgentLoadError(f"{where}: refused: '{key}' is a {type(tensor).__name__}, not a tensor")
        name = f"{where}: refused: tensor '{key}'"
        if tensor.layout != torch.strided or tensor.is_nested:
            raise AgentLoadError(f"{name} has layout {tensor.layout}; only dense (strided) tensors are accepted")
        if tensor.device.type != "cpu":
            raise AgentLoadError(f"{name} is on device '{tensor.device.type}'; only CPU tensors with data")
        if tensor.is_quantized or tensor.dtype != torch.float32:
            raise AgentLoadError(f"{name} has dtype {tensor.dtype}; only torch.float32 weights are accepted")
        shape = tuple(tensor.shape)
        if not tensor.is_contiguous():
            raise AgentLoadError(
                f"{name} claims shape {shape} with strides {tuple(tensor.stride())}; only contiguous tensors"
            )
        total += tensor.numel()
        if total > MAX_PARAMETERS:
            raise AgentLoadError(
                f"{name} of shape {shape} brings the parameters to {total}, limit {MAX_PARAMETERS}"
            )
        needed = (tensor.storage_offset() + tensor.numel()) * tensor.element_size()
        stored = tensor.untyped_storage().nbytes()
        if stored < needed:
            raise AgentLoadError(f"{name} claims shape {shape} ({needed} bytes) over a storage of {stored} bytes")
        if not bool(torch.isfinite(tensor).all()):
            raise AgentLoadError(f"{name} holds NaN or infinite values")


def _unpickler_reason(error: Exception) -> str:
    """The specific reason inside torch's long weights-only error, e.g. ``Unsupported global: ...``."""
    text = str(error)
    match = re.search(r"WeightsUnpickler error:\s*(.+?)(?:\n\n|$)", text, re.DOTALL)
    reason = match.group(1) if match else text.strip().splitlines()[0] if text.strip() else type(error).__name__
    return " ".join(reason.split()).split(" Please use")[0]  # drop torch's advice to allow-list the global


def read_agent_zip(path: str | Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The ``data`` JSON and the ``policy.pth`` state dict of an SB3 zip, without unpickling, bounded
    (module docstring); AgentLoadError naming the zip and the member otherwise."""
    import torch

    path = Path(path)
    try:
        archive = zipfile.ZipFile(path)
    except _LOAD_ERRORS as error:
        raise AgentLoadError(f"{path}: refused: not a readable zip file ({_one_line(error)})") from None
    with archive:
        _check_members(archive, str(path))
        raw_data = _read_member(archive, "data", MAX_DATA_BYTES, path)
        raw_policy = _read_member(archive, "policy.pth", MAX_UNCOMPRESSED_BYTES, path)
    try:
        data = json.loads(raw_data)
    except RecursionError:
        raise AgentLoadError(f"{path}: refused: member 'data' is JSON nested too deeply") from None
    except ValueError as error:  # UnicodeDecodeError, JSONDecodeError, an integer of too many digits
        raise AgentLoadError(f"{path}: refused: member 'data' is not JSON ({_one_line(error)})") from None
    if not isinstance(data, dict):
        raise AgentLoadError(f"{path}: refused: member 'data' must be a JSON object")
    _check_torch_archive(raw_policy, path)
    try:
        with warnings.catch_warnings():  # torch warns about the pickle protocol of crafted files
            warnings.simplefilter("ignore")
            state = torch.load(io.BytesIO(raw_policy), map_location="cpu", weights_only=True)
    except Exception as error:  # torch raises UnpicklingError, RuntimeError, EOFError, ...
        raise AgentLoadError(
            f"{path}: refused: 'policy.pth' is not a plain tensor state dict (it would need unpickling "
            f"objects beyond tensors, which could run code): {_unpickler_reason(error)}"
        ) from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise AgentLoadError(f"{path}: refused: 'policy.pth' must map parameter names to tensors")
    check_tensors(state, path)
    return data, state


def _family_from_state(state: dict[str, Any], path: Path) -> str:
    if "actor.mu.weight" in state:
        return "sac"
    if "action_net.weight" in state and "mlp_extractor.policy_net.0.weight" in state:
        return "ppo"
    raise AgentLoadError(
        f"{path}: refused: 'policy.pth' is neither an SB3 SAC MlpPolicy (actor.mu.weight) nor a "
        "PPO MlpPolicy (action_net.weight, mlp_extractor.policy_net.*)"
    )


def _class_name(field: Any) -> str | None:
    """The class name SB3 leaves readable next to a pickled class (``<function Name.__init__ ...>``)."""
    if not isinstance(field, dict):
        return None
    match = re.match(r"<function (\w+)\.__init__", str(field.get("__init__", "")))
    return match.group(1) if match else None


def infer_algo(data: dict[str, Any], state: dict[str, Any], path: str | Path = "agent.zip") -> str:
    """``ppo``, ``sac`` or a SAC variant, from the zip's state-dict keys and data keys (no unpickling)."""
    path = Path(path)
    family = _family_from_state(state, path)
    missing = [key for key in _DATA_KEYS[family] if key not in data]
    if missing:
        raise AgentLoadError(
            f"{path}: refused: the weights are a {family.upper()} policy but 'data' lacks {missing}; "
            f"only SB3 {family.upper()} zips are accepted"
        )
    _check_policy_class(data, family, path)
    if family == "sac":
        return SAC_VARIANT_BUFFERS.get(_class_name(data.get("replay_buffer_class")) or "", "sac")
    return family


def _check_policy_class(data: dict[str, Any], family: str, path: Path) -> None:
    """``data.policy_class`` is the family's SB3 ``MlpPolicy`` (read from its plain-text ``__module__`` and
    ``__init__`` repr), so that another algorithm's zip with a compatible actor (TQC's) is not labelled SAC."""
    module, name = _SB3_POLICY_CLASSES[family]
    field = data.get("policy_class")
    found = (field.get("__module__") if isinstance(field, dict) else None), _class_name(field)
    if found != (module, name):
        raise AgentLoadError(
            f"{path}: refused: member 'data': policy_class is {found[0]}.{found[1]}, but the weights are a "
            f"{family.upper()} policy, whose SB3 class is {module}.{name}"
        )


def checked_shape(shape: Any, where: str) -> tuple[int, ...]:
    """``shape`` as a tuple if it is a flat Box shape: ``SPACE_RANK`` ints >= 1 (bools refused) holding at most
    :data:`MAX_VALUES_PER_ROW` values (also the ONNX checks' limit per observation), checked before
    any space or array of that shape is built; AgentLoadError ``{where} {shape} ...`` naming the limit otherwise.

    ``where`` names the file and the field, e.g. ``agent.zip: refused: member 'data': observation_space._shape``.
    """
    shown = reprlib.repr(shape)  # a few items and digits: the declared value may be a list of 4 MB
    if not isinstance(shape, (list, tuple)):
        raise AgentLoadError(f"{where} {shown} is not a list of ints")
    if len(shape) != SPACE_RANK:
        raise AgentLoadError(
            f"{where} {shown} has rank {len(shape)}, expected {SPACE_RANK} (the safe loader takes flat Box spaces)"
        )
    values = 1
    for dim in shape:
        if not isinstance(dim, int) or isinstance(dim, bool) or dim < 1:
            raise AgentLoadError(f"{where} {shown}: dimension {reprlib.repr(dim)} is not an int >= 1")
        values *= dim
    if values > MAX_VALUES_PER_ROW:
        raise AgentLoadError(f"{where} {shown} holds {reprlib.repr(values)} values, limit {MAX_VALUES_PER_ROW}")
    return tuple(shape)


def space_shape(data: dict[str, Any], name: str, path: str | Path = "agent.zip") -> tuple[int, ...]:
    """The shape an SB3 zip's ``data`` declares for ``name`` (``observation_space`` or ``action_space``), read
    from its plain-text ``_shape`` and bounded by :func:`checked_shape`; AgentLoadError naming the zip and field."""
    field = data.get(name)
    shape = field.get("_shape") if isinstance(field, dict) else None
    if not isinstance(shape, list):
        raise AgentLoadError(f"{path}: refused: 'data' has no readable {name}._shape (a list of ints)")
    return checked_shape(shape, f"{path}: refused: member 'data': {name}._shape")


def _parse_bounds(text: Any, where: str) -> np.ndarray | None:
    """Numbers of a numpy array repr such as ``'[-1. -1.]'``; None if it is summarised (``...``)."""
    if not isinstance(text, str) or "..." in text:
        return None
    try:
        return np.array(text.replace("[", " ").replace("]", " ").split(), dtype=float)
    except ValueError:
        raise AgentLoadError(f"{where} {text[:80]!r} is not a list of numbers") from None


def recorded_spaces(data: dict[str, Any], path: str | Path = "agent.zip") -> tuple[spaces.Box, spaces.Box]:
    """The observation and action Box spaces an SB3 zip's ``data`` records, from their plain-text shapes and
    action bounds (nothing unpickled); AgentLoadError if a shape is refused (:func:`space_shape`, checked before
    either space is built) or the bounds are summarised or missing."""
    path = Path(path)
    observation_shape = space_shape(data, "observation_space", path)
    shape = space_shape(data, "action_space", path)
    field = data["action_space"]
    bounds = []
    for bound in ("low", "high"):
        where = f"{path}: refused: member 'data': action_space.{bound}"
        values = _parse_bounds(field.get(bound), where)
        if values is None or values.size not in (1, int(np.prod(shape))):
            raise AgentLoadError(f"{where} {str(field.get(bound))[:80]!r} does not give {shape} bounds")
        bounds.append(np.broadcast_to(values, shape).astype(np.float32))
    observation_space = spaces.Box(-np.inf, np.inf, observation_shape, np.float32)
    return observation_space, spaces.Box(bounds[0], bounds[1], shape, np.float32)


def _check_spaces(
    data: dict[str, Any], observation_space: spaces.Space, action_space: spaces.Space, path: Path
) -> None:
    if not isinstance(action_space, spaces.Box) or not isinstance(observation_space, spaces.Box):
        raise AgentLoadError(
            f"{path}: the safe loader supports Box observation and action spaces, the scenario has "
            f"{observation_space} and {action_space}"
        )
    for name, space in (("observation_space", observation_space), ("action_space", action_space)):
        shape = space_shape(data, name, path)
        if shape != space.shape:
            raise AgentLoadError(f"{path}: refused: the agent's {name} has shape {shape}, the scenario's {space.shape}")
    field = data["action_space"]
    for bound in ("low", "high"):
        saved = _parse_bounds(field.get(bound), f"{path}: refused: member 'data': action_space.{bound}")
        expected = getattr(action_space, bound).ravel()
        if saved is not None and (saved.shape != expected.shape or not np.allclose(saved, expected)):
            raise AgentLoadError(
                f"{path}: refused: the agent's action_space.{bound} is {field.get(bound)}, "
                f"the scenario's {getattr(action_space, bound)}"
            )


def _policy_kwargs(data: dict[str, Any], family: str, path: Path) -> tuple[str, Any]:
    """The activation name and ``net_arch`` of ``policy_kwargs``, refusing what the allow-list lacks."""
    if data.get("use_sde"):
        raise AgentLoadError(f"{path}: refused: use_sde=True (gSDE) is not supported by the safe loader")
    kwargs = data.get("policy_kwargs") or {}
    if not isinstance(kwargs, dict):
        raise AgentLoadError(f"{path}: refused: policy_kwargs must be a JSON object, got {kwargs!r}")
    activation = _DEFAULT_ACTIVATION[family]
    net_arch = None
    for key, value in kwargs.items():
        if key in (":type:", ":serialized:") or key in _INERT_POLICY_KWARGS:
            continue
        if key == "net_arch":
            net_arch = value
        elif key == "activation_fn":
            match = re.fullmatch(r"<class 'torch\.nn\.modules\.activation\.(\w+)'>", str(value))
            if not match or match.group(1) not in _ACTIVATIONS:
                raise AgentLoadError(
                    f"{path}: refused: policy_kwargs.activation_fn {value!r} is not one of "
                    f"torch.nn.{sorted(_ACTIVATIONS)}"
                )
            activation = _ACTIVATIONS[match.group(1)]
        elif key in ("use_sde", "squash_output"):
            if value:
                raise AgentLoadError(f"{path}: refused: policy_kwargs.{key}=True is not supported")
        elif key == "features_extractor_class":
            if value != _FLATTEN_EXTRACTOR:
                raise AgentLoadError(
                    f"{path}: refused: policy_kwargs.features_extractor_class {value!r}; only "
                    "FlattenExtractor (MlpPolicy) is allowed"
                )
        elif key == "features_extractor_kwargs":
            if value:
                raise AgentLoadError(f"{path}: refused: policy_kwargs.features_extractor_kwargs must be empty")
        else:
            raise AgentLoadError(f"{path}: refused: policy_kwargs.{key} is not on the allow-list")
    return activation, net_arch


def _mlp_layers(state: dict[str, Any], prefix: str, path: Path) -> list[tuple[Any, Any]]:
    """(weight, bias) of ``prefix.0``, ``prefix.2``, ... (Linear layers with activations between)."""
    layers = []
    while f"{prefix}.{2 * len(layers)}.weight" in state:
        index = 2 * len(layers)
        bias = state.get(f"{prefix}.{index}.bias")
        if bias is None:
            raise AgentLoadError(f"{path}: refused: '{prefix}.{index}.bias' is missing")
        layers.append((state[f"{prefix}.{index}.weight"], bias))
    return layers


def _check_keys(state: dict[str, Any], prefix: str, used: set[str], ignored: set[str], path: Path) -> None:
    unknown = sorted(k for k in state if k.startswith(prefix) and k not in used | ignored)
    if unknown:
        raise AgentLoadError(f"{path}: refused: unexpected parameters {unknown[:3]} in the policy: not an MlpPolicy")


def _build_network(layers: list[tuple[Any, Any]], activation: str, path: Path) -> Any:
    """An ``nn.Sequential`` of Linear layers with ``activation`` after every layer but the head."""
    from torch import nn

    modules: list[nn.Module] = []
    for i, (weight, bias) in enumerate(layers):
        if weight.ndim != 2 or bias.shape != weight.shape[:1]:
            raise AgentLoadError(
                f"{path}: refused: layer {i} has weight {tuple(weight.shape)}, bias {tuple(bias.shape)}"
            )
        if i and weight.shape[1] != layers[i - 1][0].shape[0]:
            raise AgentLoadError(f"{path}: refused: layer {i} input size does not match layer {i - 1}")
        linear = nn.Linear(weight.shape[1], weight.shape[0])
        linear.weight.data.copy_(weight)
        linear.bias.data.copy_(bias)
        modules.append(linear)
        if i < len(layers) - 1:
            modules.append(getattr(nn, activation)())
    return nn.Sequential(*modules).eval()


def _check_net_arch(net_arch: Any, family: str, hidden: list[int], path: Path) -> None:
    if net_arch is None:
        return
    expected = net_arch.get("pi") if isinstance(net_arch, dict) else net_arch
    if not isinstance(expected, list) or not all(isinstance(n, int) and not isinstance(n, bool) for n in expected):
        raise AgentLoadError(
            f"{path}: refused: member 'data': policy_kwargs.net_arch {net_arch!r} is neither a list of layer "
            "sizes nor a dict whose 'pi' is one"
        )
    if expected != hidden:
        raise AgentLoadError(
            f"{path}: refused: policy_kwargs.net_arch {net_arch} does not match the {family.upper()} "
            f"weights' hidden sizes {hidden}"
        )


class SafePolicy:
    """A rebuilt SB3 MlpPolicy actor giving exactly ``model.predict(obs, deterministic=True)``."""

    def __init__(self, network: Any, family: str, observation_space: spaces.Box, action_space: spaces.Box):
        self.network = network
        self.family = family
        self.observation_shape = observation_space.shape
        self.action_space = action_space

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """Deterministic action for one observation, or a batch of them (leading batch axis)."""
        import torch

        obs = np.asarray(observation)
        single = obs.shape == self.observation_shape
        batch = obs.reshape((-1, *self.observation_shape))
        with torch.no_grad():
            out = self.network(torch.as_tensor(batch).float())
            if self.family == "sac":
                out = torch.tanh(out)
        actions = out.cpu().numpy().reshape((-1, *self.action_space.shape))
        low, high = self.action_space.low, self.action_space.high
        # the same expressions as SB3's BasePolicy.predict / unscale_action, so results match bit for bit
        actions = low + (0.5 * (actions + 1.0) * (high - low)) if self.family == "sac" else np.clip(actions, low, high)
        return actions.squeeze(axis=0) if single else actions


def build_safe_policy(
    data: dict[str, Any],
    state: dict[str, Any],
    family: str,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    path: str | Path = "agent.zip",
) -> SafePolicy:
    """Rebuild the allow-listed deterministic actor of an SB3 zip from its JSON and weights."""
    path = Path(path)
    _check_spaces(data, observation_space, action_space, path)
    activation, net_arch = _policy_kwargs(data, family, path)
    if family == "sac":
        hidden_prefix, head = "actor.latent_pi", "actor.mu"
    else:
        hidden_prefix, head = "mlp_extractor.policy_net", "action_net"
    layers = _mlp_layers(state, hidden_prefix, path)
    used = {f"{hidden_prefix}.{2 * i}.{p}" for i in range(len(layers)) for p in ("weight", "bias")}
    used |= {f"{head}.weight", f"{head}.bias"}
    if family == "sac":
        _check_keys(state, "actor.", used, {"actor.log_std.weight", "actor.log_std.bias"}, path)
    else:
        ignored = {k for k in state if k.startswith(("mlp_extractor.value_net.", "value_net."))} | {"log_std"}
        _check_keys(state, "", used, ignored, path)
    _check_net_arch(net_arch, family, [int(w.shape[0]) for w, _ in layers], path)
    if f"{head}.bias" not in state:
        raise AgentLoadError(f"{path}: refused: '{head}.bias' is missing")
    network = _build_network([*layers, (state[f"{head}.weight"], state[f"{head}.bias"])], activation, path)
    if network[0].in_features != int(np.prod(observation_space.shape)):
        raise AgentLoadError(
            f"{path}: refused: the first layer takes {network[0].in_features} inputs, the observation has "
            f"{int(np.prod(observation_space.shape))}"
        )
    if network[-1].out_features != int(np.prod(action_space.shape)):
        raise AgentLoadError(f"{path}: refused: the policy head gives {network[-1].out_features} actions")
    return SafePolicy(network, family, observation_space, action_space)


def _trusted_policy(path: Path, family: str) -> Callable[[np.ndarray], np.ndarray]:
    """SB3's own ``load`` (unpickles the zip: only for the user's own files)."""
    from stable_baselines3 import PPO, SAC

    model = (SAC if family == "sac" else PPO).load(path, device="cpu")
    return lambda obs: model.predict(obs, deterministic=True)[0]


def load_agent(
    path: str | Path,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    *,
    algo: str | None = None,
    trust: bool = False,
) -> LoadedAgent:
    """Load an agent file as a deterministic policy for a scenario's spaces.

    A ``.onnx`` file is an ONNX model, checked and run by :func:`auvbench.evaluate.onnx_agent.load_onnx_agent`
    (never trusted: ``trust`` does not apply); any other file is an SB3 agent zip.

    Args:
        path: the agent zip or ONNX file.
        observation_space, action_space: the scenario's spaces; the agent's must match.
        algo: the expected algorithm (``ALGO_FAMILIES``); inferred from the zip when None (for an ONNX model, a
            label checked against its metadata).
        trust: use SB3's ``load`` (unpickles: only for files you trust).

    Raises:
        AgentLoadError: the file was refused; the message says why.
    """
    path = Path(path)
    if is_onnx_path(path):
        from auvbench.evaluate.onnx_agent import load_onnx_agent  # lazy: onnx and onnxruntime are an extra

        return load_onnx_agent(path, observation_space, action_space, algo=algo)
    if algo is not None and algo not in ALGO_FAMILIES:
        raise AgentLoadError(f"algo must be one of {sorted(ALGO_FAMILIES)}, got {algo!r}")
    try:
        return _load_agent(path, observation_space, action_space, algo, trust)
    except AgentLoadError:
        raise
    except _LOAD_ERRORS as error:  # a check this module lacks: still the one documented error, naming the zip
        raise AgentLoadError(
            f"{path}: refused: members 'data' and 'policy.pth' do not make an allow-listed policy: {_one_line(error)}"
        ) from None


def is_onnx_path(path: str | Path) -> bool:
    """Whether an agent file is loaded as an ONNX model: its name ends in ``ONNX_SUFFIX`` (any case)."""
    return Path(path).suffix.lower() == ONNX_SUFFIX


def _load_agent(
    path: Path, observation_space: spaces.Space, action_space: spaces.Space, algo: str | None, trust: bool
) -> LoadedAgent:
    data, state = read_agent_zip(path)
    inferred = infer_algo(data, state, path)
    if algo is not None and ALGO_FAMILIES[algo] != ALGO_FAMILIES[inferred]:
        raise AgentLoadError(f"{path}: --algo {algo} but the zip holds a {ALGO_FAMILIES[inferred].upper()} policy")
    name = algo or inferred
    if trust:
        policy = _trusted_policy(path, ALGO_FAMILIES[name])
    else:
        policy = build_safe_policy(data, state, ALGO_FAMILIES[name], observation_space, action_space, path)
    return LoadedAgent(str(path), sha256_file(path), name, policy)
