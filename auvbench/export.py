"""``python -m auvbench.export agent.zip --out policy.onnx``: an SB3 agent zip as an ONNX policy.

The zip is read by the evaluator's safe loader (:mod:`auvbench.evaluate.loading`: its JSON and weights only,
never unpickled) into the allow-listed deterministic actor of SB3's SAC (and the project's PER and ERE variants)
or PPO ``MlpPolicy``. That actor is written as an ONNX graph of default-domain operators, built node by node
(:func:`actor_graph`), with the float32 arithmetic of the loader, so that the ONNX policy's actions equal the
zip's to float rounding:

* one ``Gemm`` per Linear layer (``transB=1``: the weight as torch stores it), the activation between layers
  (``Relu``, ``Tanh``, ``Elu``, ``LeakyRelu``, ``SiLU`` as ``x * Sigmoid(x)``, ``GELU`` through ``Erf``);
* SAC: ``tanh`` of the head, rescaled to the action space as SB3 does: ``low + (0.5 * (a + 1)) * (high - low)``;
* PPO: the Gaussian mean, clipped to the action space (``Max`` with ``low``, then ``Min`` with ``high``).

The graph takes ``observation`` (float32 ``[batch, obs_dim]``) and gives ``action`` (float32 ``[batch,
act_dim]``); its metadata names the algorithm (``auvbench.algo``) and the zip's sha256. Before writing, the
exporter loads the graph through the ONNX loader (:mod:`auvbench.evaluate.onnx_agent`, every check an evaluated
file gets) and compares its actions with the zip's on ``CHECK_OBSERVATIONS`` observations; a difference above
``CHECK_TOLERANCE`` is an error and nothing is written. The observations are drawn and compared in batches of at
most ``CHECK_BATCH_VALUES`` values, and their shape is the zip's, bounded by the loader before anything is drawn
(:func:`auvbench.evaluate.loading.checked_shape`), so the check's memory is bounded whatever the zip declares.

The file is written atomically (a temporary file, then a rename) and an existing file is never replaced unless
``--force`` is given. Exit status 0 on success, 1 with a one-line reason on stderr on any failure, 2 for bad
arguments.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auvbench import __version__
from auvbench.evaluate.loading import ALGO_FAMILIES, MAX_PARAMETERS, checked_shape
from auvbench.extras import require_extra

OPSET = 17
"""Default-domain opset of the exported graph (ONNX Runtime 1.14 and later run it)."""
IR_VERSION = 8
"""ONNX IR version of the exported file (the one opset 17 was released with)."""
INPUT_NAME = "observation"
OUTPUT_NAME = "action"
CHECK_OBSERVATIONS = 1000
"""Observations on which the exported policy's actions are compared with the zip's before writing."""
CHECK_BATCH_VALUES = MAX_PARAMETERS
"""Observation values drawn and compared in one batch of the check (16 MB of float64 draws): the 1000 observations
of a 6-value observation space are one batch, those of the widest the loader accepts (``MAX_VALUES_PER_ROW``,
65,536 values) go 30 at a time."""
CHECK_TOLERANCE = 1e-5
"""Largest accepted difference between the exported and the zip's actions: float32 rounding passes (ONNX Runtime
and torch sum a layer's products in different orders; torch alone differs by 1.4e-6 between batch sizes 1 and 1000
on a 64x64 reference agent's head), a wrong graph does not."""
METADATA_SOURCE = "auvbench.source_sha256"
"""Metadata key holding the sha256 of the zip the policy was exported from."""
TOOL = "python -m auvbench.export"


@dataclass(frozen=True)
class Export:
    """An exported policy: the ONNX bytes, the algorithm and the largest action difference found by the check."""

    data: bytes
    algo: str
    max_difference: float


def _activation_nodes(name: str, x: str, out: str, prefix: str) -> list[Any]:
    """The nodes of a torch activation (the loader's allow-list) from ``x`` to ``out``."""
    from onnx import helper

    if name == "ReLU":
        return [helper.make_node("Relu", [x], [out], name=prefix)]
    if name == "Tanh":
        return [helper.make_node("Tanh", [x], [out], name=prefix)]
    if name == "ELU":
        return [helper.make_node("Elu", [x], [out], name=prefix, alpha=1.0)]
    if name == "LeakyReLU":
        return [helper.make_node("LeakyRelu", [x], [out], name=prefix, alpha=0.01)]
    if name == "SiLU":
        return [
            helper.make_node("Sigmoid", [x], [f"{prefix}_sigmoid"], name=f"{prefix}_sigmoid"),
            helper.make_node("Mul", [x, f"{prefix}_sigmoid"], [out], name=prefix),
        ]
    if name == "GELU":  # torch's exact GELU: 0.5 * x * (1 + erf(x / sqrt(2)))
        return [
            helper.make_node("Div", [x, "sqrt2"], [f"{prefix}_scaled"], name=f"{prefix}_scaled"),
            helper.make_node("Erf", [f"{prefix}_scaled"], [f"{prefix}_erf"], name=f"{prefix}_erf"),
            helper.make_node("Add", [f"{prefix}_erf", "one"], [f"{prefix}_shifted"], name=f"{prefix}_shifted"),
            helper.make_node("Mul", [x, f"{prefix}_shifted"], [f"{prefix}_product"], name=f"{prefix}_product"),
            helper.make_node("Mul", [f"{prefix}_product", "half"], [out], name=prefix),
        ]
    raise ValueError(f"activation {name!r} has no ONNX form here")


def actor_graph(
    layers: Sequence[tuple[np.ndarray, np.ndarray]],
    activation: str,
    family: str,
    low: np.ndarray,
    high: np.ndarray,
    metadata: dict[str, str],
) -> Any:
    """The ONNX ``ModelProto`` of an MLP actor: ``layers`` are (weight ``(out, in)``, bias) of each Linear layer,
    ``activation`` the torch name between them, ``family`` ``sac`` (tanh, rescaled to [low, high]) or ``ppo``
    (clipped to [low, high])."""
    from onnx import TensorProto, helper, numpy_helper

    low = np.asarray(low, dtype=np.float32).reshape(1, -1)
    high = np.asarray(high, dtype=np.float32).reshape(1, -1)
    act_dim = int(layers[-1][0].shape[0])
    initializers = [
        numpy_helper.from_array(np.float32(value), name) for name, value in (("one", 1.0), ("half", 0.5))
    ] + [numpy_helper.from_array(np.float32(np.sqrt(2.0)), "sqrt2")] * (activation == "GELU")
    nodes: list[Any] = []
    x = INPUT_NAME
    for i, (weight, bias) in enumerate(layers):
        initializers += [
            numpy_helper.from_array(np.ascontiguousarray(weight, dtype=np.float32), f"layer{i}.weight"),
            numpy_helper.from_array(np.ascontiguousarray(bias, dtype=np.float32), f"layer{i}.bias"),
        ]
        linear = f"layer{i}"
        inputs = [x, f"{linear}.weight", f"{linear}.bias"]
        nodes.append(helper.make_node("Gemm", inputs, [linear], name=linear, transB=1))
        x = linear
        if i < len(layers) - 1:
            nodes += _activation_nodes(activation, x, f"{linear}_{activation.lower()}", f"{linear}_activation")
            x = f"{linear}_{activation.lower()}"
    initializers.append(numpy_helper.from_array(low, "low"))
    if family == "sac":
        initializers.append(numpy_helper.from_array(high - low, "span"))
        nodes += [
            helper.make_node("Tanh", [x], ["squashed"], name="squash"),
            helper.make_node("Add", ["squashed", "one"], ["shifted"], name="rescale_shift"),
            helper.make_node("Mul", ["half", "shifted"], ["unit"], name="rescale_half"),
            helper.make_node("Mul", ["unit", "span"], ["scaled"], name="rescale_span"),
            helper.make_node("Add", ["low", "scaled"], [OUTPUT_NAME], name="rescale_low"),
        ]
    else:
        initializers.append(numpy_helper.from_array(high, "high"))
        nodes += [
            helper.make_node("Max", [x, "low"], ["above_low"], name="clip_low"),
            helper.make_node("Min", ["above_low", "high"], [OUTPUT_NAME], name="clip_high"),
        ]
    obs_dim = int(layers[0][0].shape[1])
    graph = helper.make_graph(
        nodes,
        f"auvbench {family} actor",
        [helper.make_tensor_value_info(INPUT_NAME, TensorProto.FLOAT, ["batch", obs_dim])],
        [helper.make_tensor_value_info(OUTPUT_NAME, TensorProto.FLOAT, ["batch", act_dim])],
        initializers,
    )
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", OPSET)],
        ir_version=IR_VERSION,
        producer_name="auvbench.export",
        producer_version=__version__,
    )
    helper.set_model_props(model, metadata)
    return model


def export_zip(path: str | Path, *, algo: str | None = None) -> Export:
    """The ONNX bytes of an SB3 agent zip's deterministic actor, checked against the zip (module docstring)."""
    from auvbench.evaluate.loading import (
        ALGO_FAMILIES,
        AgentLoadError,
        build_safe_policy,
        infer_algo,
        read_agent_zip,
        recorded_spaces,
        sha256_file,
    )

    path = Path(path)
    data, state = read_agent_zip(path)
    inferred = infer_algo(data, state, path)
    if algo is not None and ALGO_FAMILIES[algo] != ALGO_FAMILIES[inferred]:
        raise AgentLoadError(f"{path}: --algo {algo} but the zip holds a {ALGO_FAMILIES[inferred].upper()} policy")
    name = algo or inferred
    family = ALGO_FAMILIES[name]
    observation_space, action_space = recorded_spaces(data, path)
    policy = build_safe_policy(data, state, family, observation_space, action_space, path)
    linears = [module for module in policy.network if hasattr(module, "weight")]
    activations = {type(module).__name__ for module in policy.network if not hasattr(module, "weight")}
    layers = [(m.weight.detach().numpy(), m.bias.detach().numpy()) for m in linears]
    metadata = {"auvbench.algo": name, METADATA_SOURCE: sha256_file(path)}
    model = actor_graph(layers, activations.pop() if activations else "ReLU", family, action_space.low,
                        action_space.high, metadata)  # fmt: skip
    exported = model.SerializeToString()
    difference = _check_against_zip(exported, policy, observation_space, action_space, path)
    return Export(exported, name, difference)


def check_batches(
    observation_shape: tuple[int, ...],
    n: int = CHECK_OBSERVATIONS,
    seed: int = 0,
    batch_values: int = CHECK_BATCH_VALUES,
) -> Iterator[np.ndarray]:
    """``n`` float32 observations uniform in [-1.5, 1.5] (the env's normalised range and a little beyond), in
    consecutive batches of at most ``batch_values`` values (at least one observation each) drawn from one generator,
    so that together they are the same numbers whatever the batch size. The shape is bounded as the loader bounds a
    zip's (:func:`auvbench.evaluate.loading.checked_shape`: AgentLoadError) before anything is drawn."""
    shape = checked_shape(tuple(observation_shape), "check_observations: observation_shape")
    rows = max(1, batch_values // int(np.prod(shape)))
    generator = np.random.default_rng(seed)
    for start in range(0, n, rows):
        yield generator.uniform(-1.5, 1.5, (min(rows, n - start), *shape)).astype(np.float32)


def check_observations(observation_shape: tuple[int, ...], n: int = CHECK_OBSERVATIONS, seed: int = 0) -> np.ndarray:
    """The ``n`` observations of :func:`check_batches` as one float32 array (one batch of float64 draws at a time)."""
    shape = checked_shape(tuple(observation_shape), "check_observations: observation_shape")
    observations = np.empty((n, *shape), dtype=np.float32)
    start = 0
    for batch in check_batches(observation_shape, n, seed):
        observations[start : start + len(batch)] = batch
        start += len(batch)
    return observations


def _check_against_zip(exported: bytes, policy: Any, observation_space: Any, action_space: Any, path: Path) -> float:
    """Load the exported bytes through the ONNX loader and compare its actions with the zip's on the observations
    of :func:`check_batches`, batch by batch; the largest difference (an error above ``CHECK_TOLERANCE``)."""
    import tempfile

    from auvbench.evaluate.onnx_agent import load_onnx_agent

    with tempfile.TemporaryDirectory() as folder:
        candidate = Path(folder) / "policy.onnx"
        candidate.write_bytes(exported)
        loaded = load_onnx_agent(candidate, observation_space, action_space)
    differences = [
        float(np.max(np.abs(loaded.policy(batch) - policy(batch)))) for batch in check_batches(observation_space.shape)
    ]
    difference = float(np.max(differences))  # NaN, if any, is kept: it fails the test below
    if not difference <= CHECK_TOLERANCE:
        raise RuntimeError(
            f"{path}: the exported policy's actions differ from the zip's by {difference:.3g} on "
            f"{CHECK_OBSERVATIONS} observations, more than {CHECK_TOLERANCE:g}; nothing written"
        )
    return difference


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=TOOL,
        description="Export the deterministic actor of a Stable-Baselines3 SAC (PER, ERE) or PPO MlpPolicy zip as "
        "an ONNX policy for python -m auvbench.evaluate and the leaderboard. The zip is read by the safe loader "
        "(never unpickled); the exported actions are checked against the zip's before the file is written.",
    )
    parser.add_argument("agent", type=Path, metavar="AGENT_ZIP", help="the SB3 agent zip")
    parser.add_argument("--out", type=Path, required=True, help="the ONNX file to write, e.g. policy.onnx")
    parser.add_argument(
        "--algo",
        choices=sorted(ALGO_FAMILIES),
        help="the zip's algorithm; default: read from the zip (state-dict and data keys)",
    )
    parser.add_argument("--force", action="store_true", help="replace --out if it exists (default: refuse)")
    return parser


def run(args: argparse.Namespace) -> str:
    """Export, check and write; the line to print."""
    require_extra("eval", TOOL)
    require_extra("onnx", TOOL)
    import torch

    from auvbench.files import write_atomic_bytes

    torch.set_num_threads(1)
    if args.out.exists() and not args.force:
        raise FileExistsError(f"{args.out} exists; give --force to replace it")
    exported = export_zip(args.agent, algo=args.algo)
    write_atomic_bytes(args.out, exported.data, replace=args.force)
    return (
        f"wrote {args.out} ({len(exported.data)} bytes, {exported.algo}); its actions differ from the zip's by at "
        f"most {exported.max_difference:.1e} on {CHECK_OBSERVATIONS} observations"
    )


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        print(run(args))
    except Exception as error:  # the CLI boundary: any failure becomes one line and a non-zero status
        print(f"auvbench.export: error: {_one_line(error)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
