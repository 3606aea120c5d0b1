"""``python -m auvbench.export``: an SB3 zip as an ONNX policy with the zip's actions and the zip's metrics."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import SCENARIO, train_agent

from auvbench.evaluate.agents import evaluate_agent_files
from auvbench.evaluate.loading import AgentLoadError, load_agent
from auvbench.evaluate.onnx_agent import MAX_VALUES_PER_ROW
from auvbench.evaluate.result import dumps_result

pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
from auvbench.export import CHECK_BATCH_VALUES, check_batches, check_observations, export_zip, main

V1_SCENARIO = "auvbench/RandomStatic-v1"
REPO = Path(__file__).resolve().parents[2]
REFERENCE_AGENT = REPO / "leaderboard/reference/runs/SingleObstacle-v0/et-sac-ere/seed0/agent.zip"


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


def test_the_check_observations_come_in_bounded_batches_of_the_same_numbers() -> None:
    (whole,) = check_batches((6,))  # a scenario's observations: the 1000 are one batch, as before
    np.testing.assert_array_equal(whole, check_observations((6,)))
    assert [len(batch) for batch in check_batches((6,), n=10, batch_values=20)] == [3, 3, 3, 1]
    np.testing.assert_array_equal(np.concatenate(list(check_batches((6,), n=10, batch_values=20))), whole[:10])
    wide = list(check_batches((MAX_VALUES_PER_ROW,), n=70))
    assert [len(batch) for batch in wide] == [30, 30, 10]
    assert all(batch.size <= CHECK_BATCH_VALUES and batch.dtype == np.float32 for batch in wide)
    np.testing.assert_array_equal(np.concatenate(wide), check_observations((MAX_VALUES_PER_ROW,), n=70))
    for draw in (lambda: next(check_batches((1_900_000,))), lambda: check_observations((MAX_VALUES_PER_ROW + 1,), 1)):
        with pytest.raises(AgentLoadError, match=r"^check_observations: observation_shape \(\d+,\) holds \d+ values, "
                           r"limit 65536$"):  # fmt: skip
            draw()


def wide_agent(dim: int, destination: Path) -> Path:
    """The committed SAC-ERE reference agent as a consistent actor on ``dim``-value observations: one hidden unit
    (first layer ``(1, dim)``: 1.9M values stay under the parameter limit), its critics dropped."""
    import torch
    from zips import read_data, rewrite_zip

    with zipfile.ZipFile(REFERENCE_AGENT) as archive:
        state = torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)
    state = {k: v for k, v in state.items() if k.startswith("actor.") and not k.startswith("actor.latent_pi.")}
    state |= {"actor.latent_pi.0.weight": torch.full((1, dim), 1e-3), "actor.latent_pi.0.bias": torch.zeros(1),
              "actor.mu.weight": torch.ones(1, 1), "actor.log_std.weight": torch.zeros(1, 1)}  # fmt: skip
    buffer = io.BytesIO()
    torch.save(state, buffer)
    data = read_data(REFERENCE_AGENT)
    data["observation_space"]["_shape"] = [dim]
    data["policy_kwargs"]["net_arch"] = [1]
    return rewrite_zip(REFERENCE_AGENT, destination, data=data, members={"policy.pth": buffer.getvalue()})


def declaring(field: str, shape: list[int], destination: Path) -> Path:
    """The reference agent with ``field._shape`` declared as ``shape`` (its weights unchanged)."""
    from zips import read_data, rewrite_zip

    data = read_data(REFERENCE_AGENT)
    data[field]["_shape"] = shape
    return rewrite_zip(REFERENCE_AGENT, destination, data=data)


MEASURED_EXPORTS = """
import json, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (int(sys.argv[1]), int(sys.argv[1])))
from auvbench.export import main

def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux

records = []
for agent in sys.argv[2:]:
    before = peak_mib()
    records.append((main([agent, "--out", agent + ".onnx"]), peak_mib() - before))
print(json.dumps(records))
"""
"""Exports each agent of ``argv[2:]`` under an address-space limit of ``argv[1]`` bytes, printing the exit status
and the growth of the peak resident memory (MiB) of each."""


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS and ru_maxrss in KiB are Linux's")
def test_the_red_teams_shapes_are_refused_in_bounded_memory(tmp_path) -> None:
    """Under a 1.5 GiB address-space limit (an export of a reference agent peaks at about 0.75 GiB), each hostile
    zip is refused in one line naming the field, the limit and the value, and peaks at no more memory than the
    reference export did; the widest accepted observation exports, its 1000 check observations (256 MiB of float32)
    drawn in batches. Before the fix they needed 14.2 GiB, 37.3 GiB, 9.31 GiB and 924 MB, and the widest 1 GiB."""
    hostile = {
        wide_agent(1_900_000, tmp_path / "obs1900000.zip"): "observation_space._shape [1900000] holds 1900000 values, "
        "limit 65536",
        declaring("action_space", [100_000, 100_000], tmp_path / "act.zip"): "action_space._shape [100000, 100000] "
        "has rank 2, expected 1 (the safe loader takes flat Box spaces)",
        declaring("observation_space", [100_000, 100_000], tmp_path / "obs.zip"): "observation_space._shape [100000, "
        "100000] has rank 2, expected 1 (the safe loader takes flat Box spaces)",
        declaring("observation_space", [8000, 8000], tmp_path / "obs8000.zip"): "observation_space._shape [8000, "
        "8000] has rank 2, expected 1 (the safe loader takes flat Box spaces)",
    }
    assert all(path.stat().st_size < 10_000_000 for path in hostile)
    widest = wide_agent(MAX_VALUES_PER_ROW, tmp_path / "widest.zip")
    reference = tmp_path / "reference.zip"
    reference.write_bytes(REFERENCE_AGENT.read_bytes())  # first: its export loads every library
    agents = [reference, widest, *hostile]  # the peak only grows: the widest before the hostile, which fail anyway
    done = subprocess.run(
        [sys.executable, "-c", MEASURED_EXPORTS, str(3 * 2**29), *map(str, agents)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"},
    )
    assert done.returncode == 0, done.stderr
    records = json.loads(done.stdout.splitlines()[-1])
    assert [code for code, _ in records] == [0, 0, 1, 1, 1, 1], done.stderr
    assert done.stderr.splitlines() == [
        f"auvbench.export: error: {path}: refused: member 'data': {message}" for path, message in hostile.items()
    ]
    # the widest took 770 MiB more than the reference export before the fix, now about 40; the hostile ones no more than
    # reading the zip (the 1.9M-value zip's 7.6 MB of weights: about 25 MiB), the 8000 x 8000 one 630 MiB before
    assert records[1][1] < 128, records
    assert all(growth < 64 for _, growth in records[2:]), records
    assert load_agent(widest.with_suffix(".zip.onnx"), gym.spaces.Box(-1, 1, (MAX_VALUES_PER_ROW,)),
                      gym.spaces.Box(-1, 1, (1,))).format == "onnx"  # fmt: skip
