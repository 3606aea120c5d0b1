"""ONNX policies in the evaluator: the same actions as the graph computes, and a one-line refusal of every hostile
file before the cost it bounds is paid (SPEC §9)."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import jsonschema
import numpy as np
import pytest
from conftest import SCENARIO
from onnx_models import ACT_DIM, OBS_DIM, mlp_model, reference_actions, save, with_node

from auvbench.evaluate.loading import MAX_PARAMETERS, AgentLoadError, load_agent
from auvbench.evaluate.onnx_agent import ALLOWED_OPS, MAX_NODES, MAX_ONNX_BYTES, MAX_VALUES_PER_ROW

onnx = pytest.importorskip("onnx")
from onnx import TensorProto, helper, numpy_helper  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def env() -> gym.Env:
    return gym.make(SCENARIO)


def refusal(path: Path, env: gym.Env) -> str:
    """The one-line refusal of ``path``, without its leading ``<path>: ``."""
    with pytest.raises(AgentLoadError) as caught:
        load_agent(path, env.observation_space, env.action_space)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    return message.removeprefix(f"{path}: ")


def test_an_onnx_policy_acts_as_its_graph_computes(env, tmp_path) -> None:
    path = save(mlp_model(), tmp_path / "policy.onnx")
    agent = load_agent(path, env.observation_space, env.action_space)
    assert (agent.format, agent.algo, agent.sha256) == ("onnx", None, hashlib.sha256(path.read_bytes()).hexdigest())
    observations = np.random.default_rng(1).uniform(-1, 1, (1000, OBS_DIM)).astype(np.float32)
    np.testing.assert_allclose(agent.policy(observations), reference_actions(observations), atol=1e-6)
    assert agent.policy(observations).shape == (1000, ACT_DIM)
    assert agent.policy(observations[0]).shape == (ACT_DIM,)
    assert load_agent(path, env.observation_space, env.action_space, algo="sac").algo == "sac"  # a label


def test_actions_outside_the_space_are_clipped_as_the_env_clips_them(env, tmp_path) -> None:
    path = save(mlp_model(scale=5.0), tmp_path / "loud.onnx")
    agent = load_agent(path, env.observation_space, env.action_space)
    observations = np.random.default_rng(2).uniform(-1, 1, (500, OBS_DIM)).astype(np.float32)
    raw = reference_actions(observations, scale=5.0)
    assert np.abs(raw).max() > 1
    np.testing.assert_allclose(agent.policy(observations), np.clip(raw, -1, 1), atol=1e-6)


def test_the_session_is_single_threaded_without_custom_ops(env, tmp_path) -> None:
    agent = load_agent(save(mlp_model(), tmp_path / "p.onnx"), env.observation_space, env.action_space)
    options = agent.policy.session.get_session_options()
    assert (options.intra_op_num_threads, options.inter_op_num_threads) == (1, 1)
    assert agent.policy.session.get_providers() == ["CPUExecutionProvider"]


def test_allowed_ops_exclude_control_flow_and_data_sized_outputs() -> None:
    assert {"MatMul", "Gemm", "Add", "Mul", "Sub", "Div", "Tanh", "Relu", "Sigmoid", "Clip", "Concat"} <= ALLOWED_OPS
    assert {"Reshape", "Conv", "GRU", "LSTM"} <= ALLOWED_OPS
    assert not {"If", "Loop", "Scan", "Range", "Tile", "Pad", "Resize", "NonZero", "RandomNormal"} & ALLOWED_OPS


def test_the_documented_operator_list_is_the_allow_list() -> None:
    text = (REPO / "docs" / "evaluation.md").read_text()
    listed = text.split("<!-- onnx-ops:start", 1)[1].split("-->", 1)[1].split("<!-- onnx-ops:end -->", 1)[0]
    assert listed.strip() == ", ".join(f"`{op}`" for op in sorted(ALLOWED_OPS))


# Hostile files: each refused in one line naming the file, the part, the limit and the value.


def test_external_data_pointing_outside_the_file_is_refused(env, tmp_path) -> None:
    model = mlp_model()
    weight = model.graph.initializer[0]
    weight.ClearField("raw_data")
    weight.data_location = TensorProto.EXTERNAL
    for key, value in (("location", "../../../../etc/passwd"), ("offset", "0"), ("length", "192")):
        weight.external_data.add(key=key, value=value)
    path = save(model, tmp_path / "external.onnx")
    assert refusal(path, env) == (
        "refused: initializer 'w0' keeps its data outside the file (external data, location "
        "'../../../../etc/passwd'); only self-contained models are accepted"
    )


def test_a_custom_domain_op_is_refused(env, tmp_path) -> None:
    evil = helper.make_node("RunShell", ["h5"], ["h5b"], name="evil", domain="com.evil")
    model = with_node(mlp_model(), evil)
    model.opset_import.append(helper.make_opsetid("com.evil", 1))
    path = save(model, tmp_path / "custom.onnx")
    assert refusal(path, env) == (
        "refused: opset_import names the custom domain 'com.evil'; only the default ONNX domain is allowed"
    )
    del model.opset_import[1]  # the node alone, its domain undeclared
    path = save(model, tmp_path / "custom-node.onnx")
    assert refusal(path, env) == (
        "refused: node 6 ('evil', op 'RunShell') is in the custom domain 'com.evil'; only the default ONNX domain "
        "is allowed"
    )


def test_an_oversized_initializer_is_refused_before_any_array_is_built(env, tmp_path) -> None:
    model = mlp_model()
    huge = TensorProto(name="w0", data_type=TensorProto.FLOAT, dims=[20000, 20000], raw_data=b"\0" * 16)
    model.graph.initializer[0].CopyFrom(huge)
    path = save(model, tmp_path / "oversized.onnx")
    assert path.stat().st_size < 2000
    assert refusal(path, env) == (
        f"refused: initializer 'w0' of shape (20000, 20000) brings the parameters to 400000000, limit {MAX_PARAMETERS}"
    )


def test_an_initializer_whose_data_does_not_fill_its_shape_is_refused(env, tmp_path) -> None:
    model = mlp_model()
    model.graph.initializer[1].CopyFrom(
        TensorProto(name="b0", data_type=TensorProto.FLOAT, dims=[8], raw_data=bytes(16))
    )
    assert refusal(save(model, tmp_path / "short.onnx"), env) == (
        "refused: initializer 'b0' claims shape (8,) (8 values) but stores 4"
    )


def test_too_many_parameters_are_refused(env, tmp_path) -> None:
    extra = numpy_helper.from_array(np.zeros(MAX_PARAMETERS, np.float32), "ballast")
    path = save(mlp_model(extra_initializers=(extra,)), tmp_path / "heavy.onnx")
    assert refusal(path, env) == (
        f"refused: initializer 'ballast' of shape ({MAX_PARAMETERS},) brings the parameters to "
        f"{MAX_PARAMETERS + 6 * 8 + 8 + 8 + 1 + 1}, limit {MAX_PARAMETERS}"
    )


def test_a_file_too_big_is_refused_unread(env, tmp_path) -> None:
    path = tmp_path / "big.onnx"
    with path.open("wb") as handle:  # sparse: takes no disk space
        handle.truncate(MAX_ONNX_BYTES + 1)
    assert refusal(path, env) == f"refused: the ONNX file is {MAX_ONNX_BYTES + 1} bytes, limit {MAX_ONNX_BYTES}"


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"\xff\xff\xff\xff not protobuf", "refused: not an ONNX model (protobuf does not parse: DecodeError: "),
        (b"", "refused: not an ONNX model (no graph)"),
    ],
)
def test_bytes_that_are_not_a_model_are_refused(env, tmp_path, content, expected) -> None:
    path = tmp_path / "garbage.onnx"
    path.write_bytes(content)
    assert refusal(path, env).startswith(expected)


def test_a_malformed_graph_is_refused_by_the_checker(env, tmp_path) -> None:
    model = mlp_model()
    model.graph.node[3].input[0] = "nowhere"  # reads a tensor no node makes
    message = refusal(save(model, tmp_path / "malformed.onnx"), env)
    assert message.startswith("refused: onnx.checker rejects the graph: ValidationError: ")
    assert "nowhere" in message


def test_a_truncated_model_is_refused(env, tmp_path) -> None:
    raw = mlp_model().SerializeToString()
    path = tmp_path / "truncated.onnx"
    path.write_bytes(raw[: len(raw) // 2])
    assert refusal(path, env).startswith("refused: not an ONNX model")


def test_a_control_flow_op_is_refused(env, tmp_path) -> None:
    branch = helper.make_graph(
        [helper.make_node("Identity", ["h5"], ["out"])],
        "branch",
        [],
        [helper.make_tensor_value_info("out", TensorProto.FLOAT, None)],
    )
    condition = numpy_helper.from_array(np.array(True), "condition")
    node = helper.make_node("If", ["condition"], ["h5b"], name="branch", then_branch=branch, else_branch=branch)
    path = save(with_node(mlp_model(extra_initializers=(condition,)), node), tmp_path / "if.onnx")
    assert refusal(path, env) == (
        "refused: node 6 ('branch', op 'If'): operator 'If' is a control-flow operator (allowed: "
        "auvbench.evaluate.onnx_agent.ALLOWED_OPS)"
    )


def test_an_operator_off_the_allow_list_is_refused(env, tmp_path) -> None:
    repeats = numpy_helper.from_array(np.array([1, 100000], np.int64), "repeats")
    node = helper.make_node("Tile", ["h5", "repeats"], ["h5b"], name="tile")
    path = save(with_node(mlp_model(extra_initializers=(repeats,)), node), tmp_path / "tile.onnx")
    assert refusal(path, env) == (
        "refused: node 6 ('tile', op 'Tile'): operator 'Tile' is not on the allow-list (allowed: "
        "auvbench.evaluate.onnx_agent.ALLOWED_OPS)"
    )


def test_model_local_functions_are_refused(env, tmp_path) -> None:
    model = mlp_model()
    function = helper.make_function("com.local", "Twice", ["x"], ["y"], [helper.make_node("Add", ["x", "x"], ["y"])],
                                    [helper.make_opsetid("", 17)])  # fmt: skip
    model.functions.append(function)
    assert refusal(save(model, tmp_path / "function.onnx"), env) == (
        "refused: the model defines 1 local function(s) ('Twice'); functions are not allowed"
    )


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"input_type": TensorProto.DOUBLE}, "refused: input 'obs' has dtype DOUBLE, expected FLOAT (float32)"),
        ({"obs_dim": 8}, "refused: input 'obs' is [batch, 8], the scenario's observation shape is (6,)"),
        ({"batch": 1}, "refused: input 'obs' has a fixed batch size 1; export it with a dynamic batch axis "
                       "(torch.onnx.export(..., dynamic_axes={name: {0: 'batch'}}))"),
    ],
)  # fmt: skip
def test_a_wrong_input_is_refused(env, tmp_path, change, expected) -> None:
    assert refusal(save(mlp_model(**change), tmp_path / "wrong.onnx"), env) == expected


def test_a_wrong_output_is_refused(env, tmp_path) -> None:
    model = mlp_model()
    model.graph.output[0].type.tensor_type.elem_type = TensorProto.INT64
    assert refusal(save(model, tmp_path / "int-output.onnx"), env) == (
        "refused: output 'action' has dtype INT64, expected FLOAT (float32)"
    )
    model = mlp_model()
    model.graph.output.append(helper.make_tensor_value_info("h4", TensorProto.FLOAT, ["batch", 1]))
    assert refusal(save(model, tmp_path / "two-outputs.onnx"), env) == (
        "refused: the graph has 2 outputs ['action', 'h4']; a policy gives one, the actions [batch, act_dim]"
    )
    wide = gym.spaces.Box(-1, 1, (2,), np.float32)
    path = save(mlp_model(), tmp_path / "narrow.onnx")
    with pytest.raises(AgentLoadError, match=r"output 'action' is \[batch, 1\], the scenario's action shape is \(2,\)"):
        load_agent(path, env.observation_space, wide)


def test_an_outer_product_over_the_batch_is_refused(env, tmp_path) -> None:
    transpose = helper.make_node("Transpose", ["obs"], ["obs_t"], name="transpose", perm=[1, 0])
    square = helper.make_node("MatMul", ["obs", "obs_t"], ["square"], name="square")
    path = save(mlp_model(extra_nodes=(transpose, square)), tmp_path / "square.onnx")
    assert refusal(path, env) == (
        "refused: node 8 ('square') output 'square' has shape ['batch', 'batch']: more than one batch axis"
    )


def test_an_intermediate_tensor_too_large_per_observation_is_refused(env, tmp_path) -> None:
    shape = numpy_helper.from_array(np.array([1, 2 * MAX_VALUES_PER_ROW], np.int64), "wide_shape")
    node = helper.make_node("Expand", ["h5", "wide_shape"], ["wide"], name="widen")
    path = save(mlp_model(extra_nodes=(node,), extra_initializers=(shape,)), tmp_path / "wide.onnx")
    assert refusal(path, env) == (
        f"refused: node 7 ('widen') output 'wide' has shape ['batch', {2 * MAX_VALUES_PER_ROW}]: "
        f"{2 * MAX_VALUES_PER_ROW} values per observation, limit {MAX_VALUES_PER_ROW}"
    )


def test_too_many_nodes_are_refused(env, tmp_path) -> None:
    chain = tuple(helper.make_node("Identity", [f"x{i - 1}" if i else "h5"], [f"x{i}"]) for i in range(MAX_NODES))
    assert refusal(save(mlp_model(extra_nodes=chain), tmp_path / "long.onnx"), env) == (
        f"refused: the graph has {MAX_NODES + 7} nodes, limit {MAX_NODES}"
    )


def test_non_finite_weights_and_actions_are_refused(env, tmp_path) -> None:
    model = mlp_model()
    model.graph.initializer[1].CopyFrom(numpy_helper.from_array(np.full(8, np.nan, np.float32), "b0"))
    assert refusal(save(model, tmp_path / "nan.onnx"), env) == "refused: initializer 'b0' holds NaN or infinite values"
    log = helper.make_node("Log", ["obs"], ["log_obs"], name="log")
    take = helper.make_node("ReduceSum", ["log_obs", "axis"], ["h5b"], name="sum", keepdims=1)
    axis = numpy_helper.from_array(np.array([1], np.int64), "axis")
    model = with_node(mlp_model(extra_initializers=(axis,)), take)
    model.graph.node.insert(0, log)
    message = refusal(save(model, tmp_path / "log.onnx"), env)
    assert message == (
        f"refused: a trial batch of 2 zero observations fails: ValueError: {tmp_path / 'log.onnx'}: the policy gave "
        "NaN or infinite actions"
    )


def test_metadata_naming_another_algorithm_is_refused(env, tmp_path) -> None:
    model = mlp_model()
    helper.set_model_props(model, {"auvbench.algo": "sac-ere"})
    path = save(model, tmp_path / "labelled.onnx")
    assert load_agent(path, env.observation_space, env.action_space).algo == "sac-ere"
    with pytest.raises(AgentLoadError, match=r"--algo ppo but the model's metadata 'auvbench\.algo' says sac-ere"):
        load_agent(path, env.observation_space, env.action_space, algo="ppo")
    helper.set_model_props(model, {"auvbench.algo": "rm -rf"})
    assert refusal(save(model, tmp_path / "odd.onnx"), env) == (
        "refused: metadata 'auvbench.algo' is 'rm -rf', not one of ['ppo', 'sac', 'sac-ere', 'sac-per']"
    )


# The evaluator's command line


def run_evaluate(*args: str, cwd: Path, code: str = "") -> subprocess.CompletedProcess:
    prelude = f"{code}; " if code else ""
    script = f"{prelude}import sys; from auvbench.evaluate.__main__ import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run(
        [sys.executable, "-c", script, *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"},
    )


def test_the_cli_records_the_format_and_sha256_of_mixed_agents(agent_zips, tmp_path, monkeypatch) -> None:
    from auvbench.evaluate.__main__ import main
    from auvbench.evaluate.result import load_schema

    save(mlp_model(), tmp_path / "policy.onnx")
    monkeypatch.chdir(tmp_path)
    args = ["policy.onnx", str(agent_zips["sac_64x64"]), "--scenario", SCENARIO, "--out", "r.json", "--no-progress"]
    assert main(args) == 0
    result = json.loads((tmp_path / "r.json").read_text())
    jsonschema.validate(result, load_schema())
    digest = hashlib.sha256((tmp_path / "policy.onnx").read_bytes()).hexdigest()
    assert result["agents"][0] == {"path": "policy.onnx", "sha256": digest, "algo": None, "format": "onnx"}
    assert result["agents"][1]["format"] == "sb3-zip" and result["agents"][1]["algo"] == "sac"


def test_the_cli_refuses_an_onnx_agent_whose_spaces_do_not_fit(agent_zips, tmp_path, monkeypatch, capsys) -> None:
    from auvbench.evaluate.__main__ import main

    save(mlp_model(obs_dim=12), tmp_path / "v1.onnx")
    monkeypatch.chdir(tmp_path)
    assert main(["v1.onnx", str(agent_zips["sac_64x64"]), "--scenario", SCENARIO]) == 1
    assert capsys.readouterr().err.splitlines() == [
        "auvbench.evaluate: error: v1.onnx: refused: input 'obs' is [batch, 12], the scenario's observation shape "
        "is (6,)"
    ]
    assert main(["v1.onnx", str(agent_zips["sac_64x64"])]) == 1  # the summary mode: the shapes differ
    assert "the agents have different observation/action shapes" in capsys.readouterr().err


def test_the_summary_mode_reads_the_shapes_from_the_graph(tmp_path, monkeypatch, capsys) -> None:
    from auvbench.evaluate.__main__ import main

    save(mlp_model(), tmp_path / "policy.onnx")
    monkeypatch.chdir(tmp_path)
    assert main(["policy.onnx", "--no-progress"]) == 0
    rows = [line.split()[0] for line in capsys.readouterr().out.splitlines()[2:-1]]
    assert rows == ["auvbench/SingleObstacle-v0", "auvbench/MultiObstacle-v0", "auvbench/DynamicObstacle-v0"]


def test_a_missing_onnxruntime_is_named_in_one_line(tmp_path) -> None:
    save(mlp_model(), tmp_path / "policy.onnx")
    done = run_evaluate("policy.onnx", cwd=tmp_path, code="import sys; sys.modules['onnxruntime'] = None")
    assert done.returncode == 1
    assert done.stderr.splitlines() == [
        "auvbench.evaluate: error: python -m auvbench.evaluate with an ONNX agent needs onnxruntime (not "
        'installed): pip install "auvbench[onnx]"'
    ]


def small_torch_policy(kind: str):
    """A small CNN (Conv1d over the observation) or GRU (the observation as a 2-step sequence) actor."""
    import torch

    class Policy(torch.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            if kind == "cnn":
                self.body, self.head = torch.nn.Conv1d(1, 4, 3), torch.nn.Linear(4 * (OBS_DIM - 2), ACT_DIM)
            else:
                self.body, self.head = torch.nn.GRU(OBS_DIM // 2, 8, batch_first=True), torch.nn.Linear(8, ACT_DIM)

        def forward(self, x):
            if kind == "cnn":
                return torch.tanh(self.head(torch.relu(self.body(x.unsqueeze(1))).flatten(1)))
            out, _ = self.body(x.reshape(x.shape[0], 2, OBS_DIM // 2))
            return torch.tanh(self.head(out[:, -1]))

    torch.manual_seed(0)
    return Policy().eval()


@pytest.mark.parametrize("kind", ["cnn", "gru"])
def test_small_cnn_and_gru_policies_exported_by_torch_are_accepted(env, tmp_path, kind) -> None:
    import warnings

    torch = pytest.importorskip("torch")
    policy, path = small_torch_policy(kind), tmp_path / f"{kind}.onnx"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript-based exporter's deprecation notice, the GRU's batch note
        torch.onnx.export(policy, (torch.zeros(2, OBS_DIM),), str(path), input_names=["observation"],
                          output_names=["action"], dynamic_axes={"observation": {0: "batch"}, "action": {0: "batch"}},
                          dynamo=False)  # fmt: skip
    agent = load_agent(path, env.observation_space, env.action_space)
    observations = np.random.default_rng(3).uniform(-1, 1, (300, OBS_DIM)).astype(np.float32)
    with torch.no_grad():
        expected = policy(torch.as_tensor(observations)).numpy()
    np.testing.assert_allclose(agent.policy(observations), expected, atol=1e-6)
