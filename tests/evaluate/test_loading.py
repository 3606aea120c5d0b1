"""Safe loading of SB3 zips: the same actions as SB3, and refusal of anything else (SPEC §9)."""

from __future__ import annotations

import io
import pickle

import gymnasium as gym
import numpy as np
import pytest
import torch
from conftest import SCENARIO
from zips import FileCreator, payload, poison_serialized_fields, read_data, rewrite_zip

from auvbench.evaluate.loading import AgentLoadError, infer_algo, load_agent


@pytest.fixture(scope="module")
def env() -> gym.Env:
    return gym.make(SCENARIO)


def observations(env: gym.Env) -> np.ndarray:
    """Uniform samples of the observation box plus the observations of a zigzag rollout."""
    rng = np.random.default_rng(0)
    samples = rng.uniform(-1, 1, size=(200, *env.observation_space.shape)).astype(np.float32)
    obs, _ = env.reset(seed=0)
    rollout = [obs]
    for t in range(80):
        obs, _, terminated, truncated, _ = env.step(np.array([np.sin(t / 5)], np.float32))
        rollout.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
    return np.concatenate([samples, np.stack(rollout)])


@pytest.mark.parametrize("name", ["sac_default", "sac_64x64", "sac_custom", "ppo_default", "ppo_custom"])
def test_safe_policy_equals_sb3_predict(agent_zips, env, name) -> None:
    from stable_baselines3 import PPO, SAC

    path = agent_zips[name]
    model = (SAC if name.startswith("sac") else PPO).load(path, device="cpu")
    agent = load_agent(path, env.observation_space, env.action_space)
    assert agent.algo == name.split("_")[0]
    obs = observations(env)
    expected = np.stack([model.predict(o, deterministic=True)[0] for o in obs])
    got = np.stack([agent.policy(o) for o in obs])
    assert got.dtype == expected.dtype and got.shape == expected.shape == (len(obs), 1)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(agent.policy(obs), model.predict(obs, deterministic=True)[0])
    assert len(np.unique(got)) > 10  # the policy is not a constant: the comparison means something


def test_trust_uses_sb3_load(agent_zips, env) -> None:
    agent = load_agent(agent_zips["sac_64x64"], env.observation_space, env.action_space, trust=True)
    safe = load_agent(agent_zips["sac_64x64"], env.observation_space, env.action_space)
    obs = observations(env)[:20]
    np.testing.assert_array_equal([agent.policy(o) for o in obs], [safe.policy(o) for o in obs])
    assert len(agent.sha256) == 64


def test_payload_is_live(tmp_path) -> None:
    """Control: the crafted payload really creates its file when unpickled."""
    target = tmp_path / "pwned"
    pickle.loads(payload(target))
    assert target.exists()


@pytest.mark.parametrize(
    ("form", "message"),
    [
        ("raw pickle", r"member 'policy.pth': refused: not torch's zip format"),
        ("torch.save", r"refused: 'policy.pth' is not a plain tensor state dict"),
    ],
)
def test_malicious_policy_pth_is_refused(agent_zips, env, tmp_path, form, message) -> None:
    target = tmp_path / "pwned"
    if form == "raw pickle":
        content = payload(target)
    else:
        buffer = io.BytesIO()
        torch.save({"actor.mu.weight": FileCreator(target)}, buffer)
        content = buffer.getvalue()
    evil = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "evil.zip", members={"policy.pth": content})
    with pytest.raises(AgentLoadError, match=message):
        load_agent(evil, env.observation_space, env.action_space)
    assert not target.exists()


def test_malicious_serialized_fields_are_never_decoded(agent_zips, env, tmp_path) -> None:
    target = tmp_path / "pwned"
    data = poison_serialized_fields(read_data(agent_zips["sac_64x64"]), target)
    assert sum(isinstance(v, dict) and ":serialized:" in v for v in data.values()) >= 5
    evil = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "evil.zip", data=data)
    agent = load_agent(evil, env.observation_space, env.action_space)
    agent.policy(np.zeros(env.observation_space.shape, np.float32))
    assert not target.exists()


def test_pickled_policy_kwargs_with_unknown_class_is_refused(agent_zips, env, tmp_path) -> None:
    target = tmp_path / "pwned"
    data = read_data(agent_zips["sac_custom"])
    assert ":serialized:" in data["policy_kwargs"]  # a custom activation makes SB3 pickle policy_kwargs
    data["policy_kwargs"]["activation_fn"] = "<class 'evil.Activation'>"
    evil = rewrite_zip(agent_zips["sac_custom"], tmp_path / "evil.zip", data=poison_serialized_fields(data, target))
    with pytest.raises(AgentLoadError, match=r"policy_kwargs.activation_fn \"<class 'evil.Activation'>\" is not one"):
        load_agent(evil, env.observation_space, env.action_space)
    assert not target.exists()


def modified(agent_zips, tmp_path, name="sac_64x64", **changes):
    data = read_data(agent_zips[name])
    for key, value in changes.items():
        data[key] = value
    return rewrite_zip(agent_zips[name], tmp_path / "modified.zip", data=data)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"use_sde": True}, "use_sde=True"),
        ({"policy_kwargs": {"net_arch": [64, 64], "dropout": 0.1}}, "policy_kwargs.dropout is not on the allow-list"),
        ({"policy_kwargs": {"net_arch": [32, 32]}}, r"net_arch \[32, 32\] does not match .* hidden sizes \[64, 64\]"),
        (
            {"policy_kwargs": {"features_extractor_class": "<class 'my.CNN'>"}},
            "features_extractor_class .* only FlattenExtractor",
        ),
        ({"ent_coef": None, "target_entropy": None}, None),
    ],
)
def test_unsupported_data_is_refused(agent_zips, env, tmp_path, changes, message) -> None:
    path = modified(agent_zips, tmp_path, **changes)
    if message is None:  # data keys present (even as null): still a SAC zip
        load_agent(path, env.observation_space, env.action_space)
        return
    with pytest.raises(AgentLoadError, match=message):
        load_agent(path, env.observation_space, env.action_space)


def test_missing_algorithm_keys_are_refused(agent_zips, env, tmp_path) -> None:
    data = read_data(agent_zips["sac_64x64"])
    del data["ent_coef"]
    path = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "m.zip", data=data)
    with pytest.raises(AgentLoadError, match=r"weights are a SAC policy but 'data' lacks \['ent_coef'\]"):
        load_agent(path, env.observation_space, env.action_space)


def test_space_mismatches_are_refused(agent_zips, env) -> None:
    path = agent_zips["ppo_default"]
    wide = gym.spaces.Box(-1, 1, (8,), np.float32)
    with pytest.raises(AgentLoadError, match=r"observation_space has shape \(6,\), the scenario's \(8,\)"):
        load_agent(path, wide, env.action_space)
    double = gym.spaces.Box(-2, 2, (1,), np.float32)
    with pytest.raises(AgentLoadError, match=r"action_space.low is \[-1.\], the scenario's \[-2.\]"):
        load_agent(path, env.observation_space, double)


def test_algo_mismatch_and_unknown_algo(agent_zips, env) -> None:
    with pytest.raises(AgentLoadError, match="--algo ppo but the zip holds a SAC policy"):
        load_agent(agent_zips["sac_64x64"], env.observation_space, env.action_space, algo="ppo")
    with pytest.raises(AgentLoadError, match=r"algo must be one of .* got 'td3'"):
        load_agent(agent_zips["sac_64x64"], env.observation_space, env.action_space, algo="td3")
    agent = load_agent(agent_zips["sac_64x64"], env.observation_space, env.action_space, algo="sac-ere")
    assert agent.algo == "sac-ere"


def test_not_an_agent_zip(agent_zips, env, tmp_path) -> None:
    text = tmp_path / "agent.zip"
    text.write_text("hello")
    with pytest.raises(AgentLoadError, match="not a readable zip file"):
        load_agent(text, env.observation_space, env.action_space)
    stripped = rewrite_zip(agent_zips["sac_64x64"], tmp_path / "s.zip", members={"policy.pth": None})
    with pytest.raises(AgentLoadError, match=r"no 'policy\.pth' member, not an SB3 agent zip"):
        load_agent(stripped, env.observation_space, env.action_space)


def policy_class(module: str, name: str) -> dict[str, str]:
    """The plain-text companions SB3 writes next to a pickled ``policy_class``."""
    return {":type:": "<class 'abc.ABCMeta'>", "__module__": module, "__init__": f"<function {name}.__init__ at 0x7f>"}


def test_infer_algo_names_sac_variants_by_replay_buffer() -> None:
    state = {"actor.mu.weight": torch.zeros(1, 2)}
    sac_class = policy_class("stable_baselines3.sac.policies", "SACPolicy")
    base = {"ent_coef": "auto", "target_entropy": -1.0, "policy_class": sac_class}
    buffer = {":type:": "<class 'abc.ABCMeta'>", ":serialized:": "AAAA"}
    for name, algo in [("PrioritizedReplayBuffer", "sac-per"), ("EREReplayBuffer", "sac-ere"), ("ReplayBuffer", "sac")]:
        data = {**base, "replay_buffer_class": {**buffer, "__init__": f"<function {name}.__init__ at 0x7f>"}}
        assert infer_algo(data, state) == algo
    ppo = {"action_net.weight": torch.zeros(1, 2), "mlp_extractor.policy_net.0.weight": torch.zeros(2, 2)}
    ppo_class = policy_class("stable_baselines3.common.policies", "ActorCriticPolicy")
    assert infer_algo({"clip_range": {}, "n_epochs": 10, "policy_class": ppo_class}, ppo) == "ppo"
    with pytest.raises(AgentLoadError, match="neither an SB3 SAC MlpPolicy"):
        infer_algo(base, {"q.weight": torch.zeros(1)})


@pytest.mark.slow
@pytest.mark.parametrize(
    ("module", "cls", "algo"), [("baselines.per", "PERSAC", "sac-per"), ("baselines.ere", "ERESAC", "sac-ere")]
)
def test_project_sac_variants_are_recognised(env, tmp_path, module, cls, algo) -> None:
    from stable_baselines3 import SAC

    variant = getattr(pytest.importorskip(module), cls)
    torch.set_num_threads(1)
    model = variant("MlpPolicy", env, learning_starts=40, batch_size=16, policy_kwargs={"net_arch": [16]}, seed=0)
    model.learn(80)
    model.save(tmp_path / "agent.zip")
    agent = load_agent(tmp_path / "agent.zip", env.observation_space, env.action_space)
    assert agent.algo == algo
    obs = observations(env)[:50]
    reference = SAC.load(tmp_path / "agent.zip", device="cpu")
    np.testing.assert_array_equal(agent.policy(obs), reference.predict(obs, deterministic=True)[0])


def test_unreadable_space_shape_is_refused(agent_zips, env, tmp_path) -> None:
    data = read_data(agent_zips["ppo_default"])
    data["observation_space"]["_shape"] = 6
    path = rewrite_zip(agent_zips["ppo_default"], tmp_path / "m.zip", data=data)
    with pytest.raises(AgentLoadError, match=r"no readable observation_space._shape \(a list of ints\)"):
        load_agent(path, env.observation_space, env.action_space)
