"""Small ONNX policies built node by node, and hostile variants of them, for the ONNX loading tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
from onnx import TensorProto, helper, numpy_helper  # noqa: E402

OBS_DIM, ACT_DIM, HIDDEN = 6, 1, 8


def mlp_weights(seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "w0": rng.normal(0, 0.5, (OBS_DIM, HIDDEN)).astype(np.float32),
        "b0": rng.normal(0, 0.1, HIDDEN).astype(np.float32),
        "w1": rng.normal(0, 0.5, (HIDDEN, ACT_DIM)).astype(np.float32),
        "b1": rng.normal(0, 0.1, ACT_DIM).astype(np.float32),
    }


def reference_actions(observations: np.ndarray, seed: int = 0, scale: float = 1.0) -> np.ndarray:
    """What :func:`mlp_model` computes, in numpy: ``scale * tanh(relu(obs @ w0 + b0) @ w1 + b1)``."""
    w = mlp_weights(seed)
    hidden = np.maximum(observations @ w["w0"] + w["b0"], 0)
    return scale * np.tanh(hidden @ w["w1"] + w["b1"])


def mlp_model(
    seed: int = 0,
    *,
    scale: float = 1.0,
    obs_dim: int = OBS_DIM,
    batch: Any = "batch",
    extra_nodes: tuple[Any, ...] = (),
    extra_initializers: tuple[Any, ...] = (),
    input_type: int = TensorProto.FLOAT,
    opset: int = 17,
) -> Any:
    """``scale * tanh(relu(obs @ w0 + b0) @ w1 + b1)``: input ``obs`` ``[batch, obs_dim]``, output ``action``."""
    weights = mlp_weights(seed)
    if obs_dim != OBS_DIM:
        weights["w0"] = np.resize(weights["w0"], (obs_dim, HIDDEN)).astype(np.float32)
    initializers = [numpy_helper.from_array(value, name) for name, value in weights.items()]
    initializers.append(numpy_helper.from_array(np.array(scale, np.float32), "scale"))
    nodes = [
        helper.make_node("MatMul", ["obs", "w0"], ["h0"], name="layer0"),
        helper.make_node("Add", ["h0", "b0"], ["h1"], name="bias0"),
        helper.make_node("Relu", ["h1"], ["h2"], name="relu"),
        helper.make_node("MatMul", ["h2", "w1"], ["h3"], name="layer1"),
        helper.make_node("Add", ["h3", "b1"], ["h4"], name="bias1"),
        helper.make_node("Tanh", ["h4"], ["h5"], name="tanh"),
        helper.make_node("Mul", ["h5", "scale"], ["action"], name="scale"),
    ]
    graph = helper.make_graph(
        [*nodes, *extra_nodes],
        "test policy",
        [helper.make_tensor_value_info("obs", input_type, [batch, obs_dim])],
        [helper.make_tensor_value_info("action", TensorProto.FLOAT, [batch, ACT_DIM])],
        [*initializers, *extra_initializers],
    )
    return helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)], ir_version=8)


def save(model: Any, path: Path) -> Path:
    path.write_bytes(model.SerializeToString())
    return path


def with_node(model: Any, node: Any, *, after: str = "h5", output: str = "h5b") -> Any:
    """``model`` with ``node`` reading ``after`` and giving ``output``, which the scaling then reads."""
    copy = onnx.ModelProto()
    copy.CopyFrom(model)
    scale = next(n for n in copy.graph.node if n.name == "scale")
    scale.input[0] = output
    copy.graph.node.insert(len(copy.graph.node) - 1, node)
    return copy
