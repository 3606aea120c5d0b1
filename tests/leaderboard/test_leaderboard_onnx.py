"""An agent from plain PyTorch on the leaderboard: a tiny actor trained for a few steps, exported with
``torch.onnx.export``, then ``evaluate``, ``new``, ``validate``, ``verify``, ``build`` and ``check`` as for a zip."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from leaderboard_helpers import README_TEXT

from auvbench.leaderboard.__main__ import main
from auvbench.leaderboard.build import LEADERBOARD_JSON, README
from auvbench.leaderboard.validate import validate_submission
from auvbench.leaderboard.verify import reevaluate, verify_submission

pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")

SCENARIO = "auvbench/SingleObstacle-v0"
FOLDER = "leaderboard/submissions/tiny-torch"
EPISODES = 2


def train_tiny_actor(run: Path, seed: int) -> tuple[object, int]:
    """Behaviour cloning of the privileged controller for a few gradient steps, from ``EPISODES`` Monitor-logged
    episodes; the actor and the training steps taken in the env."""
    import gymnasium as gym
    import torch
    from stable_baselines3.common.monitor import Monitor

    from auvbench.controllers import AvoidanceController

    torch.manual_seed(seed)
    env = Monitor(gym.make(SCENARIO), str(run / "monitor.csv"), info_keywords=("is_success", "layout_seed"))
    observations, actions = [], []
    for episode in range(EPISODES):
        obs, _ = env.reset(seed=seed * 100 + episode)
        controller, done = AvoidanceController(), False
        while not done:
            action = np.asarray(controller(env.unwrapped), dtype=np.float32).reshape(1)
            observations.append(obs)
            actions.append(action)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    env.close()
    actor = torch.nn.Sequential(torch.nn.Linear(6, 16), torch.nn.Tanh(), torch.nn.Linear(16, 1), torch.nn.Tanh())
    optimiser = torch.optim.Adam(actor.parameters(), lr=1e-2)
    x, y = torch.as_tensor(np.stack(observations)), torch.as_tensor(np.stack(actions))
    for _ in range(30):
        optimiser.zero_grad()
        loss = torch.nn.functional.mse_loss(actor(x), y)
        loss.backward()
        optimiser.step()
    return actor.eval(), len(observations)


def export_actor(actor: object, path: Path) -> None:
    """CONTRIBUTING's export: one float32 input [batch, 6], one output [batch, 1], the batch axis dynamic."""
    import warnings

    import torch

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # torch announces its newer exporter, which needs the onnxscript package
        torch.onnx.export(
            actor, (torch.zeros(1, 6),), str(path), input_names=["observation"], output_names=["action"],
            dynamic_axes={"observation": {0: "batch"}, "action": {0: "batch"}}, dynamo=False,
        )  # fmt: skip


@pytest.fixture(scope="module")
def torch_repo(tmp_path_factory) -> tuple[Path, int]:
    """A repository root with one plain-PyTorch run exported to ONNX, its Monitor log and the evaluator's result."""
    torch = pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    from auvbench.evaluate.__main__ import main as evaluate_main

    torch.set_num_threads(1)
    root = tmp_path_factory.mktemp("repo")
    (root / README).parent.mkdir(parents=True)
    (root / README).write_text(README_TEXT)
    run = root / FOLDER / "seed0"
    run.mkdir(parents=True)
    actor, steps = train_tiny_actor(run, seed=0)
    export_actor(actor, run / "policy.onnx")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(root)
        status = evaluate_main(
            [f"{FOLDER}/seed0/policy.onnx", "--scenario", SCENARIO, "--logs", f"{FOLDER}/seed0/monitor.csv",
             "--out", f"{FOLDER}/result.json", "--no-progress"]
        )  # fmt: skip
    assert status == 0
    return root, steps


@pytest.mark.slow
def test_a_plain_pytorch_agent_goes_through_new_validate_verify_and_build(torch_repo, capsys) -> None:
    root, steps = torch_repo
    result = json.loads((root / FOLDER / "result.json").read_text())
    assert result["agents"][0]["format"] == "onnx" and result["agents"][0]["algo"] is None
    out = root / "leaderboard/submissions/tiny-torch.json"
    status = main(
        ["new", str(root / FOLDER / "result.json"), "--out", str(out), "--root", str(root), "--method", "tiny torch",
         "--submitter", "Test Suite", "--contact", "tests", "--seeds", "0", "--episodes", str(EPISODES),
         "--timesteps", str(steps)]
    )  # fmt: skip
    assert status == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "valid: leaderboard/submissions/tiny-torch.json (auvbench/SingleObstacle-v0, 1 runs)"
    )
    assert main(["verify", str(out), "--root", str(root)]) == 0  # in the sandbox's child process
    assert "verified: leaderboard/submissions/tiny-torch.json" in capsys.readouterr().out
    assert main(["build", "--root", str(root)]) == 0
    [entry] = json.loads((root / LEADERBOARD_JSON).read_text())["entries"]
    assert entry["verified"] is True and entry["rank"] == 1
    assert entry["agents"] == [{"path": f"{FOLDER}/seed0/policy.onnx", "sha256": result["agents"][0]["sha256"]}]
    assert main(["check", "--root", str(root)]) == 0


@pytest.mark.slow
def test_a_hostile_onnx_agent_fails_verification_with_its_refusal(torch_repo) -> None:
    """The graph re-hashed after a custom-domain node was added: valid files, but the re-evaluation refuses it."""
    import onnx
    from onnx import helper

    from auvbench.evaluate.loading import sha256_file

    root, _ = torch_repo
    result = json.loads((root / FOLDER / "result.json").read_text())
    hostile = root / FOLDER / "seed0" / "hostile.onnx"
    model = onnx.load(str(root / FOLDER / "seed0" / "policy.onnx"))
    model.graph.node.append(helper.make_node("Exec", ["action"], ["ignored"], domain="com.evil"))
    onnx.save(model, str(hostile))
    rel = hostile.relative_to(root).as_posix()
    result["agents"][0].update(path=rel, sha256=sha256_file(hostile))
    result["per_agent"][0]["path"] = rel
    path = root / "leaderboard/submissions/hostile.json"
    path.write_text(json.dumps({
        "schema_version": 1, "method": {"name": "hostile"}, "submitter": {"name": "Test Suite", "contact": "tests"},
        "date": "2026-12-13", "protocol": {"name": "budget", "episodes": EPISODES, "timesteps": None}, "seeds": [0],
        "result": result,
    }))  # fmt: skip
    outcome = verify_submission(validate_submission(path, root), root, reevaluate)
    assert outcome.differences == (
        f"re-evaluation failed: {rel}: refused: node 4 ('Exec') is in the custom domain 'com.evil'; only the "
        "default ONNX domain is allowed",
    )
    path.unlink()
    hostile.unlink()
