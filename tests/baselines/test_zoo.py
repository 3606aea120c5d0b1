"""ET-SAC-PER and ET-SAC-ERE through rl-zoo3's stock SAC (baselines/zoo.py) train exactly as baselines.train's."""

import importlib
import importlib.util
from pathlib import Path

import gymnasium as gym
import pytest
import torch
import yaml
from stable_baselines3 import SAC

from baselines.config import load_hyperparameters
from baselines.ere import ERESAC, EREReplayBuffer
from baselines.per import PERSAC, PrioritizedReplayBuffer
from baselines.zoo import ZOO_SETTINGS, ERETraining, PERTraining

REPO = Path(__file__).resolve().parents[2]
SMALL = {"buffer_size": 1000, "learning_starts": 100, "batch_size": 32, "policy_kwargs": {"net_arch": [16, 16]}}
METHODS = {
    "et-sac-per": (PERSAC, PrioritizedReplayBuffer, PERTraining, {"alpha": 0.6, "beta0": 0.4}, {}),
    "et-sac-ere": (
        ERESAC,
        EREReplayBuffer,
        ERETraining,
        {"eta0": 0.9, "c_min": 50},
        {"train_freq": (1, "episode"), "gradient_steps": -1},
    ),
}


def trained_weights(model) -> list[torch.Tensor]:
    return [p.detach().clone() for p in model.policy.parameters()]


@pytest.mark.parametrize("method", sorted(METHODS))
def test_stock_sac_with_the_zoo_settings_trains_as_the_method(method):
    cls, buffer, callback, buffer_kwargs, kwargs = METHODS[method]
    common = dict(SMALL, replay_buffer_kwargs=buffer_kwargs, seed=3, device="cpu", **kwargs)
    reference = cls("MlpPolicy", gym.make("Pendulum-v1"), **common)
    reference.learn(450)
    zoo = SAC("MlpPolicy", gym.make("Pendulum-v1"), replay_buffer_class=buffer, **common)
    zoo.learn(450, callback=callback())
    assert type(zoo) is cls and zoo.num_timesteps == reference.num_timesteps >= 450  # ERE: whole episodes
    assert zoo._n_updates == reference._n_updates > 0
    for ours, theirs in zip(trained_weights(zoo), trained_weights(reference), strict=True):
        assert torch.equal(ours, theirs)


def test_the_method_class_itself_is_left_alone():
    model = ERESAC("MlpPolicy", gym.make("Pendulum-v1"), **SMALL, replay_buffer_kwargs={"c_min": 50})
    model.learn(10, callback=ERETraining())
    assert type(model) is ERESAC


def test_a_stock_buffer_is_refused_with_the_config_key_named():
    model = SAC("MlpPolicy", gym.make("Pendulum-v1"), **SMALL)
    with pytest.raises(ValueError, match=r"needs PrioritizedReplayBuffer \(config key replay_buffer_class"):
        model.learn(10, callback=PERTraining())


def test_ere_refuses_a_per_step_train_frequency():
    model = SAC("MlpPolicy", gym.make("Pendulum-v1"), replay_buffer_class=EREReplayBuffer, **SMALL)
    with pytest.raises(ValueError, match="train_freq must be \\[1, episode\\]"):
        model.learn(10, callback=ERETraining())


@pytest.mark.parametrize("method", sorted(METHODS))
def test_the_config_strings_name_the_method_buffer_and_callback(method):
    cls, buffer, callback, _, _ = METHODS[method]
    document = yaml.safe_load((REPO / "baselines" / "configs" / f"{method}.yml").read_text(encoding="utf-8"))
    settings = {key: document["default"][key] for key in ("replay_buffer_class", "callback")}
    assert settings == ZOO_SETTINGS[method]
    # rl-zoo3 eval()s the buffer string in its exp_manager module (which imports importlib) and imports the callback
    # by path. Its source is read, not imported: importing rl_zoo3 patches gymnasium's TimeLimit for the process.
    spec = importlib.util.find_spec("rl_zoo3")
    if spec is None:
        pytest.skip("rl_zoo3 is not installed")
    source = (Path(spec.origin).parent / "exp_manager.py").read_text(encoding="utf-8")
    assert "\nimport importlib\n" in source
    assert eval(settings["replay_buffer_class"], {"importlib": importlib}) is buffer
    module, _, name = settings["callback"].rpartition(".")
    assert getattr(importlib.import_module(module), name) is callback
    assert callback.algorithm is cls


def test_other_zoo_settings_are_refused(tmp_path):
    (tmp_path / "et-sac-per.yml").write_text(
        "default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  callback: baselines.zoo.ERETraining\n"
    )
    with pytest.raises(ValueError, match="rl-zoo3 settings of et-sac-per must be"):
        load_hyperparameters("et-sac-per", "Pendulum-v1", tmp_path)
    (tmp_path / "et-sac.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  callback: x.Y\n")
    with pytest.raises(ValueError, match="et-sac trains with rl-zoo3's own classes"):
        load_hyperparameters("et-sac", "Pendulum-v1", tmp_path)


def test_every_reference_run_records_the_hyperparameters_the_configs_give_now():
    """The rl-zoo3-only keys stay out of what baselines.train records: the committed runs mean the same."""
    configs = sorted((REPO / "leaderboard" / "reference").rglob("config.yml"))
    assert len(configs) >= 78
    for path in configs:
        recorded = yaml.safe_load(path.read_text(encoding="utf-8"))
        # a pilot with its own configs (the PPO probe) keeps them in a configs/ folder above its runs
        own = next((d / "configs" for d in path.parents if (d / "configs").is_dir()), None)
        resolved = load_hyperparameters(recorded["algo"], recorded["scenario"], *([own] if own else []))
        as_recorded = yaml.safe_load(yaml.safe_dump(resolved, sort_keys=False))
        assert as_recorded == recorded["hyperparameters"], path
        assert list(as_recorded) == list(recorded["hyperparameters"]), path
