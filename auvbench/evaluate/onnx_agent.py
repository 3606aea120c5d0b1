"""Safe, bounded loading of ONNX policies: agents from any framework (SPEC §9: submitted agents are untrusted).

An ONNX file is a graph of standard operators; ONNX Runtime executes it without running Python code. This module
reads nothing but that graph, and refuses any file that is not a small, self-contained graph of the operators a
policy needs. Every check runs before the cost it bounds is paid, in this order:

1. the file's size on disk, before it is read (``MAX_ONNX_BYTES``, the largest member an agent zip may hold);
2. the bytes, read once, are parsed as an ONNX ``ModelProto`` (protobuf, nothing executed); the sha256 is theirs,
   and the session runs the very ``ModelProto`` that was checked;
3. the model's structure: only the default ONNX domain in ``opset_import`` (opsets ``MIN_OPSET`` to the newest the
   installed ``onnx`` knows), no model-local functions, no training info, no sparse initializers, at most
   ``MAX_NODES`` nodes, each of the default domain and on the operator allow-list :data:`ALLOWED_OPS` (no control
   flow: ``If``, ``Loop`` and ``Scan`` are not on it, and no attribute may hold a subgraph);
4. every tensor stored in the file (initializers and tensor attributes, such as ``Constant``'s value): its data
   inside the file (no external data, whose ``location`` could name any file), a numeric dtype, claimed dims whose
   product is counted before any array is built, at most ``MAX_TENSORS`` tensors and ``MAX_PARAMETERS`` values in
   all (the limits of the zip loader), a payload that holds exactly its claimed shape, finite floats;
5. ``onnx.checker.check_model``;
6. the interface: one float32 input ``[batch, obs_dim]``, one float32 output ``[batch, act_dim]``, ``obs_dim`` and
   ``act_dim`` fixed and equal to the scenario's, the batch axis dynamic;
7. strict ONNX shape inference with data propagation: every intermediate tensor must have a shape made of fixed
   sizes and at most one batch axis, at most ``MAX_VALUES_PER_ROW`` values per observation (a graph that would
   build an outer product over the batch, or a tensor whose size is only known when it runs, is refused);
8. an ONNX Runtime ``InferenceSession`` of the checked ``ModelProto`` (serialised again, read as ONNX only) on the
   CPU provider, one intra-op and one inter-op thread, sequential execution, no custom operator library; one trial
   batch of two zero observations must give a finite ``(2, act_dim)`` float32 output.

Anything that does not fit raises :class:`auvbench.evaluate.loading.AgentLoadError` (the loader's one error)
naming the file, the node, tensor or field, the limit and the value, in one line.

The policy's output is the rudder command; values outside the action space are clipped to it, as the env clips
them. The exporter (``python -m auvbench.export``) writes ``auvbench.algo`` into the model's metadata; a model
without it is reported with the algorithm the caller names (``--algo``), or none.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from auvbench.evaluate.loading import (
    ALGO_FAMILIES,
    MAX_MEMBER_BYTES,
    MAX_PARAMETERS,
    MAX_TENSORS,
    MAX_VALUES_PER_ROW,
    AgentLoadError,
    LoadedAgent,
    _one_line,
    is_onnx_path,
)

ONNX_FORMAT = "onnx"
"""The ``format`` an ONNX agent is recorded with in the result (SB3 zips: ``sb3-zip``)."""
MAX_ONNX_BYTES = MAX_MEMBER_BYTES
"""Size of the ONNX file on disk (32 MiB, the largest member an agent zip may hold; 2M float32 weights are 8 MB)."""
MAX_NODES = 1_000
"""Nodes of the graph (an MLP policy has about 10, a small CNN or GRU policy exported by torch 30 to 60)."""
MIN_OPSET = 7
"""Oldest default-domain opset accepted (ONNX Runtime supports 7 and later)."""
METADATA_ALGO = "auvbench.algo"
"""Metadata key naming the algorithm that trained the policy (written by ``python -m auvbench.export``)."""
INPUT_DTYPE = np.float32
__all__ = [
    "ALLOWED_OPS",
    "OnnxModel",
    "OnnxPolicy",
    "check_onnx_file",
    "is_onnx_path",
    "load_onnx_agent",
    "onnx_shapes",
]

ALLOWED_OPS: frozenset[str] = frozenset(
    {
        # linear algebra and elementwise arithmetic
        "MatMul", "Gemm", "Add", "Sub", "Mul", "Div", "Neg", "Abs", "Sqrt", "Reciprocal", "Pow", "Exp", "Log",
        "Erf", "Min", "Max", "Sum", "Mean", "Sign", "Floor", "Ceil", "Round",
        # activations
        "Tanh", "Relu", "LeakyRelu", "PRelu", "Elu", "Selu", "Celu", "Sigmoid", "HardSigmoid", "HardSwish",
        "Softplus", "Softsign", "Gelu", "Mish", "Softmax", "LogSoftmax", "Clip",
        # comparisons (torch exports clamps and masks with them)
        "Where", "Equal", "Greater", "GreaterOrEqual", "Less", "LessOrEqual", "Not", "And", "Or",
        # shapes: every output size follows from the inputs' (checked by shape inference below)
        "Concat", "Reshape", "Flatten", "Squeeze", "Unsqueeze", "Transpose", "Identity", "Constant", "Shape",
        "Gather", "Slice", "Split", "Cast", "Expand", "ConstantOfShape",
        # reductions and normalisation
        "ReduceMean", "ReduceSum", "ReduceMax", "ReduceMin", "BatchNormalization", "LayerNormalization",
        "Dropout",
        # small CNN and recurrent layers (a recurrent layer iterates over a sequence axis of fixed length)
        "Conv", "MaxPool", "AveragePool", "GlobalAveragePool", "GlobalMaxPool", "GRU", "LSTM", "RNN",
    }
)  # fmt: skip
"""Operators of the default ONNX domain a policy may use: what MLPs and small CNN or GRU policies need. Control
flow (``If``, ``Loop``, ``Scan``), random generators, string, sequence and optional operators, and anything whose
output size is read from the data (``Range``, ``Tile``, ``Pad``, ``Resize``, ``TopK``, ``NonZero``) are not on
it."""

_ALLOWED_DTYPES = {1: "float_data", 11: "double_data", 10: "int32_data", 7: "int64_data", 6: "int32_data",
                   3: "int32_data", 2: "int32_data", 9: "int32_data"}  # fmt: skip
"""TensorProto dtypes a stored tensor may have (FLOAT, DOUBLE, FLOAT16, INT64, INT32, INT8, UINT8, BOOL) and the
typed field that holds its values when it has no ``raw_data``."""


@dataclass(frozen=True)
class OnnxModel:
    """An ONNX file that passed the structural checks: its bytes, sha256, parsed model and interface."""

    path: Path
    raw: bytes
    sha256: str
    model: Any
    input_name: str
    output_name: str
    observation_shape: tuple[int, ...]
    action_shape: tuple[int, ...]
    algo: str | None


def _require_modules(path: Path) -> None:
    from auvbench.extras import require_extra

    require_extra("onnx", f"the ONNX agent {path}")


def read_onnx_file(path: str | Path) -> tuple[bytes, Any]:
    """The file's bytes and the parsed ``ModelProto``, the size checked before reading; nothing else done."""
    import onnx
    from google.protobuf.message import DecodeError

    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as error:
        raise AgentLoadError(f"{path}: refused: cannot read the ONNX file ({_one_line(error)})") from None
    if size > MAX_ONNX_BYTES:
        raise AgentLoadError(f"{path}: refused: the ONNX file is {size} bytes, limit {MAX_ONNX_BYTES}")
    try:
        with path.open("rb") as handle:
            raw = handle.read(MAX_ONNX_BYTES + 1)
    except OSError as error:
        raise AgentLoadError(f"{path}: refused: cannot read the ONNX file ({_one_line(error)})") from None
    if len(raw) > MAX_ONNX_BYTES:
        raise AgentLoadError(f"{path}: refused: the ONNX file is over {MAX_ONNX_BYTES} bytes, limit {MAX_ONNX_BYTES}")
    try:
        model = onnx.ModelProto.FromString(raw)
    except (DecodeError, ValueError, RuntimeError) as error:
        raise AgentLoadError(
            f"{path}: refused: not an ONNX model (protobuf does not parse: {_one_line(error)})"
        ) from None
    if not model.HasField("graph"):
        raise AgentLoadError(f"{path}: refused: not an ONNX model (no graph)")
    return raw, model


def _check_opsets(model: Any, path: Path) -> None:
    import onnx

    newest = onnx.defs.onnx_opset_version()
    default = [entry for entry in model.opset_import if entry.domain in ("", "ai.onnx")]
    for entry in model.opset_import:
        if entry.domain not in ("", "ai.onnx"):
            raise AgentLoadError(
                f"{path}: refused: opset_import names the custom domain '{entry.domain}'; only the default ONNX "
                "domain is allowed"
            )
    if len(default) != 1:
        raise AgentLoadError(
            f"{path}: refused: opset_import must name the default ONNX domain once, got {len(default)}"
        )
    version = default[0].version
    if not MIN_OPSET <= version <= newest:
        raise AgentLoadError(f"{path}: refused: opset {version} of the default domain, allowed {MIN_OPSET} to {newest}")


def _check_structure(model: Any, path: Path) -> None:
    """Opsets, functions, training info, node count, node domains and operators, subgraphs."""
    _check_opsets(model, path)
    if len(model.functions):
        raise AgentLoadError(
            f"{path}: refused: the model defines {len(model.functions)} local function(s) "
            f"('{model.functions[0].name}'); functions are not allowed"
        )
    if len(model.training_info):
        raise AgentLoadError(f"{path}: refused: the model holds training_info (graphs beyond the policy)")
    graph = model.graph
    if len(graph.sparse_initializer):
        raise AgentLoadError(f"{path}: refused: graph has sparse initializers; only dense tensors are accepted")
    if len(graph.node) > MAX_NODES:
        raise AgentLoadError(f"{path}: refused: the graph has {len(graph.node)} nodes, limit {MAX_NODES}")
    for index, node in enumerate(graph.node):
        name = f"node {index} ('{node.name}', op '{node.op_type}')" if node.name else f"node {index} ('{node.op_type}')"
        if node.domain not in ("", "ai.onnx"):
            raise AgentLoadError(
                f"{path}: refused: {name} is in the custom domain '{node.domain}'; only the default ONNX domain "
                "is allowed"
            )
        if node.op_type not in ALLOWED_OPS:
            kind = "a control-flow operator" if node.op_type in ("If", "Loop", "Scan") else "not on the allow-list"
            raise AgentLoadError(
                f"{path}: refused: {name}: operator '{node.op_type}' is {kind} (allowed: "
                "auvbench.evaluate.onnx_agent.ALLOWED_OPS)"
            )
        for attribute in node.attribute:
            if attribute.ref_attr_name:
                raise AgentLoadError(f"{path}: refused: {name}: attribute '{attribute.name}' refers to a function")
            if attribute.HasField("g") or len(attribute.graphs):
                raise AgentLoadError(f"{path}: refused: {name}: attribute '{attribute.name}' holds a subgraph")
            if attribute.HasField("sparse_tensor") or len(attribute.sparse_tensors):
                raise AgentLoadError(f"{path}: refused: {name}: attribute '{attribute.name}' holds a sparse tensor")


def _stored_tensors(model: Any) -> tuple[list[tuple[str, Any]], int]:
    """Every tensor stored in the graph (initializers, then tensor attributes of nodes) with a name for messages,
    and the count of numbers held in list attributes (``Constant``'s ``value_floats``, ``value_ints``, ...)."""
    tensors = [(f"initializer '{tensor.name}'", tensor) for tensor in model.graph.initializer]
    listed = 0
    for index, node in enumerate(model.graph.node):
        label = node.name or node.op_type
        for attribute in node.attribute:
            where = f"node {index} ('{label}') attribute '{attribute.name}'"
            if attribute.HasField("t"):
                tensors.append((where, attribute.t))
            tensors += [(where, tensor) for tensor in attribute.tensors]
            listed += len(attribute.floats) + len(attribute.ints)
    return tensors, listed


def _claimed_size(dims: tuple[int, ...]) -> int:
    """The product of ``dims``, stopping once it passes ``MAX_PARAMETERS`` (so huge claims cost nothing)."""
    count = 1
    for d in dims:
        count *= d
        if count > MAX_PARAMETERS:
            return count
    return count


def _check_tensors(model: Any, path: Path) -> None:
    """External data, dtype, claimed size (counted before any array is built), payload size, finite floats."""
    import onnx
    from onnx import numpy_helper

    tensors, total = _stored_tensors(model)
    if len(tensors) > MAX_TENSORS:
        raise AgentLoadError(f"{path}: refused: the graph stores {len(tensors)} tensors, limit {MAX_TENSORS}")
    if total > MAX_PARAMETERS:
        raise AgentLoadError(f"{path}: refused: node attributes list {total} numbers, limit {MAX_PARAMETERS}")
    for name, tensor in tensors:
        if tensor.data_location == onnx.TensorProto.EXTERNAL or len(tensor.external_data):
            location = next((entry.value for entry in tensor.external_data if entry.key == "location"), "")
            raise AgentLoadError(
                f"{path}: refused: {name} keeps its data outside the file (external data, location {location!r}); "
                "only self-contained models are accepted"
            )
        if tensor.data_type not in _ALLOWED_DTYPES:
            dtype = _dtype_name(tensor.data_type)
            raise AgentLoadError(f"{path}: refused: {name} has dtype {dtype}; only numeric tensors are accepted")
        dims = tuple(tensor.dims)
        if any(d < 0 for d in dims):
            raise AgentLoadError(f"{path}: refused: {name} claims negative dims {dims}")
        count = _claimed_size(dims)
        total += count
        if total > MAX_PARAMETERS:
            raise AgentLoadError(
                f"{path}: refused: {name} of shape {dims} brings the parameters to {total}, limit {MAX_PARAMETERS}"
            )
        itemsize = onnx.helper.tensor_dtype_to_np_dtype(tensor.data_type).itemsize
        if tensor.HasField("raw_data"):
            stored, complete = len(tensor.raw_data) // itemsize, len(tensor.raw_data) == count * itemsize
        else:
            stored = len(getattr(tensor, _ALLOWED_DTYPES[tensor.data_type]))
            complete = stored == count
        if not complete:
            raise AgentLoadError(f"{path}: refused: {name} claims shape {dims} ({count} values) but stores {stored}")
        floating = tensor.data_type in (onnx.TensorProto.FLOAT, onnx.TensorProto.DOUBLE, onnx.TensorProto.FLOAT16)
        if floating and not bool(np.isfinite(numpy_helper.to_array(tensor)).all()):
            raise AgentLoadError(f"{path}: refused: {name} holds NaN or infinite values")


def _dtype_name(data_type: int) -> str:
    import onnx

    return (
        onnx.TensorProto.DataType.Name(data_type) if data_type in onnx.TensorProto.DataType.values() else str(data_type)
    )


def _dims(value: Any) -> list[int | str | None] | None:
    """The shape of a ``ValueInfoProto``: an int per fixed dim, the name of a symbolic one, None if unknown."""
    tensor_type = value.type.tensor_type
    if not value.type.HasField("tensor_type") or not tensor_type.HasField("shape"):
        return None
    return [
        d.dim_value if d.HasField("dim_value") else (d.dim_param if d.HasField("dim_param") else None)
        for d in tensor_type.shape.dim
    ]


def _check_interface(model: Any, path: Path) -> tuple[str, str, int, int]:
    """One float32 input ``[batch, obs_dim]``, one float32 output ``[batch, act_dim]``: names and sizes."""
    import onnx

    graph = model.graph
    stored = {tensor.name for tensor in graph.initializer}
    inputs = [value for value in graph.input if value.name not in stored]
    if len(inputs) != 1:
        raise AgentLoadError(
            f"{path}: refused: the graph has {len(inputs)} inputs {[v.name for v in inputs]}; a policy takes one, "
            "the observations [batch, obs_dim]"
        )
    if len(graph.output) != 1:
        raise AgentLoadError(
            f"{path}: refused: the graph has {len(graph.output)} outputs {[v.name for v in graph.output]}; a policy "
            "gives one, the actions [batch, act_dim]"
        )
    sizes = []
    for role, value in (("input", inputs[0]), ("output", graph.output[0])):
        elem_type = value.type.tensor_type.elem_type if value.type.HasField("tensor_type") else None
        if elem_type != onnx.TensorProto.FLOAT:
            found = _dtype_name(elem_type) if elem_type is not None else "none (not a tensor)"
            raise AgentLoadError(f"{path}: refused: {role} '{value.name}' has dtype {found}, expected FLOAT (float32)")
        dims = _dims(value)
        if dims is None or len(dims) != 2:
            raise AgentLoadError(
                f"{path}: refused: {role} '{value.name}' has shape {dims}, expected [batch, "
                f"{'obs_dim' if role == 'input' else 'act_dim'}]"
            )
        if isinstance(dims[0], int) and dims[0] > 0:
            raise AgentLoadError(
                f"{path}: refused: {role} '{value.name}' has a fixed batch size {dims[0]}; export it with a dynamic "
                "batch axis (torch.onnx.export(..., dynamic_axes={name: {0: 'batch'}}))"
            )
        if not isinstance(dims[1], int) or dims[1] < 1:
            raise AgentLoadError(
                f"{path}: refused: {role} '{value.name}' has shape {dims}; its second axis must be fixed"
            )
        sizes.append(dims[1])
    return inputs[0].name, graph.output[0].name, sizes[0], sizes[1]


def _check_intermediate_shapes(model: Any, input_name: str, obs_dim: int, path: Path) -> None:
    """Strict shape inference with data propagation on a copy whose input's batch axis is one named symbol:
    every node output has fixed sizes and at most one batch axis, at most ``MAX_VALUES_PER_ROW`` values per row."""
    import onnx
    from onnx import shape_inference

    copy = onnx.ModelProto()
    copy.CopyFrom(model)
    del copy.graph.value_info[:]
    batch = "batch"  # the only symbol left: the value_info is dropped and both interface dims renamed
    for value in copy.graph.input:
        if value.name == input_name:
            value.type.tensor_type.shape.dim[0].Clear()
            value.type.tensor_type.shape.dim[0].dim_param = batch
    for value in copy.graph.output:
        value.type.tensor_type.shape.dim[0].Clear()
        value.type.tensor_type.shape.dim[0].dim_param = batch
    try:
        inferred = shape_inference.infer_shapes(copy, check_type=True, strict_mode=True, data_prop=True)
    except Exception as error:  # onnx raises InferenceError, ValidationError, RuntimeError, ...
        raise AgentLoadError(f"{path}: refused: the graph fails ONNX shape inference: {_one_line(error)}") from None
    shapes = {value.name: _dims(value) for value in [*inferred.graph.value_info, *inferred.graph.output]}
    shapes[input_name] = [batch, obs_dim]
    shapes.update({tensor.name: list(tensor.dims) for tensor in inferred.graph.initializer})
    for index, node in enumerate(inferred.graph.node):
        for output in node.output:
            if not output:
                continue
            dims = shapes.get(output)
            where = f"{path}: refused: node {index} ('{node.name or node.op_type}') output '{output}'"
            if dims is None or any(d is None or (isinstance(d, str) and d != batch) for d in dims):
                raise AgentLoadError(
                    f"{where} has shape {dims}, which shape inference cannot bound (every size must follow from "
                    "the input's)"
                )
            if sum(d == batch for d in dims) > 1:
                raise AgentLoadError(f"{where} has shape {dims}: more than one batch axis")
            values = int(np.prod([d for d in dims if isinstance(d, int)], dtype=np.int64))
            per_row = batch in dims
            limit = MAX_VALUES_PER_ROW if per_row else MAX_PARAMETERS
            if values > limit:
                unit = " per observation" if per_row else ""
                raise AgentLoadError(f"{where} has shape {dims}: {values} values{unit}, limit {limit}")


def _metadata_algo(model: Any, path: Path) -> str | None:
    values = [entry.value for entry in model.metadata_props if entry.key == METADATA_ALGO]
    if not values:
        return None
    if len(values) > 1 or values[0] not in ALGO_FAMILIES:
        raise AgentLoadError(
            f"{path}: refused: metadata '{METADATA_ALGO}' is {values[0][:40]!r}, not one of {sorted(ALGO_FAMILIES)}"
        )
    return values[0]


def check_onnx_file(path: str | Path) -> OnnxModel:
    """Read and check an ONNX policy file (steps 1-7 of the module docstring), without running it."""
    import onnx

    path = Path(path)
    _require_modules(path)
    raw, model = read_onnx_file(path)
    _check_structure(model, path)
    _check_tensors(model, path)
    try:
        onnx.checker.check_model(model)
    except Exception as error:  # ValidationError and whatever a malformed graph makes the checker raise
        raise AgentLoadError(f"{path}: refused: onnx.checker rejects the graph: {_one_line(error)}") from None
    input_name, output_name, obs_dim, act_dim = _check_interface(model, path)
    _check_intermediate_shapes(model, input_name, obs_dim, path)
    algo = _metadata_algo(model, path)
    digest = hashlib.sha256(raw).hexdigest()
    return OnnxModel(path, raw, digest, model, input_name, output_name, (obs_dim,), (act_dim,), algo)


def onnx_shapes(path: str | Path) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The observation and action shapes an ONNX policy's graph declares (checked, not run)."""
    checked = check_onnx_file(path)
    return checked.observation_shape, checked.action_shape


def inference_session(raw: bytes) -> Any:
    """An ONNX Runtime session for a checked model's bytes (read as ONNX, never as ORT's flatbuffer format): CPU
    provider, one thread each way, sequential execution, no custom operator library (none is ever registered)."""
    import onnxruntime

    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
    options.log_severity_level = 3  # errors only: a refusal is reported by this module, in one line
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")  # a shared CPU: no busy waiting
    options.add_session_config_entry("session.load_model_format", "ONNX")  # never ONNX Runtime's own ORT format
    return onnxruntime.InferenceSession(raw, sess_options=options, providers=["CPUExecutionProvider"])


class OnnxPolicy:
    """A checked ONNX policy in an ONNX Runtime session: ``obs -> action`` for one observation or a batch."""

    def __init__(self, checked: OnnxModel, session: Any, action_space: spaces.Box) -> None:
        self.path = checked.path
        self.session = session
        self.input_name = checked.input_name
        self.observation_shape = checked.observation_shape
        self.action_space = action_space

    def raw_actions(self, observation: np.ndarray) -> np.ndarray:
        """The graph's output for a batch ``(n, obs_dim)``, unclipped; ValueError if it is not finite."""
        batch = np.ascontiguousarray(np.asarray(observation, dtype=INPUT_DTYPE).reshape((-1, *self.observation_shape)))
        (out,) = self.session.run(None, {self.input_name: batch})
        out = np.asarray(out)
        expected = (batch.shape[0], *self.action_space.shape)
        if out.shape != expected:
            raise ValueError(f"{self.path}: the policy gave actions of shape {out.shape} for {expected}")
        if not np.isfinite(out).all():
            raise ValueError(f"{self.path}: the policy gave NaN or infinite actions")
        return out

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """Deterministic action(s), clipped to the action space (as the env clips a command outside [-1, 1])."""
        obs = np.asarray(observation)
        single = obs.shape == self.observation_shape
        actions = np.clip(self.raw_actions(obs), self.action_space.low, self.action_space.high)
        return actions[0] if single else actions


def _check_spaces(checked: OnnxModel, observation_space: spaces.Space, action_space: spaces.Space) -> None:
    path = checked.path
    if not isinstance(observation_space, spaces.Box) or not isinstance(action_space, spaces.Box):
        raise AgentLoadError(
            f"{path}: ONNX agents need Box observation and action spaces, the scenario has {observation_space} "
            f"and {action_space}"
        )
    for role, declared, space in (
        ("input", checked.observation_shape, observation_space),
        ("output", checked.action_shape, action_space),
    ):
        if declared != space.shape:
            name = checked.input_name if role == "input" else checked.output_name
            kind = "observation" if role == "input" else "action"
            raise AgentLoadError(
                f"{path}: refused: {role} '{name}' is [batch, {declared[0]}], the scenario's {kind} shape is "
                f"{space.shape}"
            )


def load_onnx_agent(
    path: str | Path,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    *,
    algo: str | None = None,
) -> LoadedAgent:
    """Load an ONNX policy for a scenario's spaces (module docstring); AgentLoadError if it is refused.

    Args:
        path: the ``.onnx`` file.
        observation_space, action_space: the scenario's; the graph's input and output sizes must match.
        algo: the algorithm that trained it (``ALGO_FAMILIES``), a label: the graph does not say. It must agree
            with the model's ``auvbench.algo`` metadata when that is present; None reports the metadata's.
    """
    if algo is not None and algo not in ALGO_FAMILIES:
        raise AgentLoadError(f"algo must be one of {sorted(ALGO_FAMILIES)}, got {algo!r}")
    checked = check_onnx_file(path)
    if algo is not None and checked.algo is not None and algo != checked.algo:
        raise AgentLoadError(
            f"{checked.path}: --algo {algo} but the model's metadata '{METADATA_ALGO}' says {checked.algo}"
        )
    _check_spaces(checked, observation_space, action_space)
    try:
        session = inference_session(checked.model.SerializeToString())  # exactly the ModelProto checked
    except Exception as error:  # onnxruntime raises its own Fail, InvalidGraph, NotImplemented, ...
        raise AgentLoadError(
            f"{checked.path}: refused: ONNX Runtime cannot load the graph: {_one_line(error)}"
        ) from None
    policy = OnnxPolicy(checked, session, action_space)
    trial = np.zeros((2, *checked.observation_shape), dtype=INPUT_DTYPE)
    try:
        out = policy.raw_actions(trial)
    except Exception as error:
        raise AgentLoadError(
            f"{checked.path}: refused: a trial batch of 2 zero observations fails: {_one_line(error)}"
        ) from None
    if out.dtype != np.float32:
        raise AgentLoadError(f"{checked.path}: refused: output '{checked.output_name}' is {out.dtype}, not float32")
    return LoadedAgent(str(path), checked.sha256, algo or checked.algo, policy, ONNX_FORMAT)
