"""``python -m auvbench.export``: an SB3 zip as an ONNX policy with the zip's actions and the zip's metrics."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from conftest import SCENARIO, train_agent

from auvbench.evaluate.agents import evaluate_agent_files
from auvbench.evaluate.loading import load_agent
from auvbench.evaluate.result import dumps_result

pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
from auvbench.export import check_observations, export_zip, main

V1_SCENARIO = "auvbench/RandomStatic-v1"


@pytest.fixture(scope="module")
def env() -> gym.Env:
    return gym.make(SCENARIO)


def visited_observations(env: gym.Env, n: int = 1000) -> np.ndarray:
    """Observations of zigzag episodes from training seeds (what a policy meets), ``n`` of them."""
    rollout, t = [], 0
    obs, _ = env.reset(seed=0)
    while len(rollout) < n:
        rollout.append(obs)
        obs, _, terminated, truncated, _ = env.step(np.array([np.sin(t / 7)], np.float32))
        t += 1
        if terminated or truncated:
            obs, _ = env.reset(seed=t)
    return np.stack(rollout).astype(np.float32)


def export_to(path, out) -> None:
    assert main([str(path), "--out", str(out)]) == 0


def actions_agree(zip_path, onnx_path, env, observations: np.ndarray) -> float:
    from_zip = load_agent(zip_path, env.observation_space, env.action_space)
    from_onnx = load_agent(onnx_path, env.observation_space, env.action_space)
    assert from_onnx.format == "onnx" and from_onnx.algo == from_zip.algo
    return float(np.max(np.abs(from_onnx.policy(observations) - from_zip.policy(observations))))


@pytest.mark.parametrize("name", ["sac_default", "sac_64x64", "sac_custom", "ppo_default", "ppo_custom"])
def test_exported_actions_equal_the_zips_on_1000_observations(agent_zips, env, tmp_path, name) -> None:
    out = tmp_path / f"{name}.onnx"
    export_to(agent_zips[name], out)
    for observations in (visited_observations(env), check_observations(env.observation_space.shape)):
        assert len(observations) == 1000
        assert actions_agree(agent_zips[name], out, env, observations) <= 1e-6


@pytest.mark.slow
@pytest.mark.parametrize(("module", "cls", "algo"), [("baselines.per", "PERSAC", "sac-per"),
                                                     ("baselines.ere", "ERESAC", "sac-ere")])  # fmt: skip
def test_the_project_sac_variants_export(env, tmp_path, module, cls, algo) -> None:
    import torch

    variant = getattr(pytest.importorskip(module), cls)
    torch.set_num_threads(1)
    model = variant("MlpPolicy", env, learning_starts=40, batch_size=16, policy_kwargs={"net_arch": [16]}, seed=0)
    model.learn(80)
    model.save(tmp_path / "agent.zip")
    export_to(tmp_path / "agent.zip", tmp_path / "policy.onnx")
    assert load_agent(tmp_path / "policy.onnx", env.observation_space, env.action_space).algo == algo
    assert actions_agree(tmp_path / "agent.zip", tmp_path / "policy.onnx", env, visited_observations(env)) <= 1e-6


CONTINUOUS = ("min_distance", "min_clearance", "path_length", "episode_return", "reward_per_step")
"""Per-episode numbers that follow the trajectory continuously: an action that differs by float rounding moves
them in their last digits (as batched and single-env rollouts of the same zip do, ``evaluate.agents``)."""


@pytest.mark.slow
def test_the_evaluators_metrics_are_identical_on_the_canonical_protocol(tmp_path) -> None:
    """A SAC agent trained on the v1 random scenario, evaluated on its 1,000 test seeds (batched) as a zip and as
    the exported ONNX policy: the same metrics, per-run numbers and episode outcomes; per-episode distances and
    returns equal to 1e-5."""
    zip_path = train_agent("sac", {"net_arch": [32, 32]}, tmp_path / "agent.zip", env=gym.make(V1_SCENARIO))
    export_to(zip_path, tmp_path / "policy.onnx")
    results = [json.loads(dumps_result(evaluate_agent_files([p], V1_SCENARIO, progress=False)))
               for p in (zip_path, tmp_path / "policy.onnx")]  # fmt: skip
    assert results[0]["evaluation"]["episodes_per_agent"] == 1000
    assert [a["format"] for a in results[0]["agents"] + results[1]["agents"]] == ["sb3-zip", "onnx"]
    episodes = [result["per_agent"][0].pop("episodes") for result in results]
    for result in results:
        del result["agents"], result["per_agent"][0]["path"]
    assert results[0] == results[1]  # metrics, evaluation, scenario, every per-run mean
    for from_zip, from_onnx in zip(*episodes, strict=True):
        for key in CONTINUOUS:
            np.testing.assert_allclose(from_onnx.pop(key), from_zip.pop(key), rtol=0, atol=1e-5)
        assert from_onnx == from_zip  # seed, success, collision, out of bounds, lengths, unsafe steps, triggers


def test_the_exporter_never_replaces_a_file_unless_forced(agent_zips, tmp_path, capsys) -> None:
    out = tmp_path / "policy.onnx"
    out.write_bytes(b"mine")
    assert main([str(agent_zips["sac_64x64"]), "--out", str(out)]) == 1
    assert capsys.readouterr().err.splitlines() == [f"auvbench.export: error: {out} exists; give --force to replace it"]
    assert out.read_bytes() == b"mine"
    assert main([str(agent_zips["sac_64x64"]), "--out", str(out), "--force"]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {out} (")
    assert out.read_bytes() != b"mine" and [p.name for p in tmp_path.iterdir()] == ["policy.onnx"]


def test_the_exporter_refuses_what_the_safe_loader_refuses(agent_zips, tmp_path, capsys) -> None:
    from zips import poison_serialized_fields, read_data, rewrite_zip

    marker = tmp_path / "pwned"
    data = poison_serialized_fields(read_data(agent_zips["sac_64x64"]), marker)
    poisoned = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "poisoned.zip", data=data)
    export_to(poisoned, tmp_path / "poisoned.onnx")  # every payload is left undecoded: nothing runs
    assert not marker.exists()
    text = tmp_path / "agent.zip"
    text.write_text("hello")
    assert main([str(text), "--out", str(tmp_path / "x.onnx")]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"auvbench.export: error: {text}: refused: not a readable zip file")
    assert not (tmp_path / "x.onnx").exists()
    assert main([str(agent_zips["sac_64x64"]), "--out", str(tmp_path / "y.onnx"), "--algo", "ppo"]) == 1
    assert "--algo ppo but the zip holds a SAC policy" in capsys.readouterr().err


def test_the_export_names_its_source_and_algorithm(agent_zips) -> None:
    import onnx

    from auvbench.evaluate.loading import sha256_file

    exported = export_zip(agent_zips["ppo_custom"])
    model = onnx.ModelProto.FromString(exported.data)
    metadata = {entry.key: entry.value for entry in model.metadata_props}
    assert metadata == {"auvbench.algo": "ppo", "auvbench.source_sha256": sha256_file(agent_zips["ppo_custom"])}
    assert [node.op_type for node in model.graph.node] == ["Gemm", "Relu", "Gemm", "Max", "Min"]
