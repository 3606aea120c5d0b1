"""Hyperparameter files (baselines/configs/*.yml, baselines/config.py; SPEC §8)."""

import pytest

from baselines.algorithms import ALGORITHMS
from baselines.config import load_hyperparameters

SCENARIOS = [
    "auvbench/SingleObstacle-v0",
    "auvbench/MultiObstacle-v0",
    "auvbench/DynamicObstacle-v0",
    "auvbench/RandomStatic-v0",
    "auvbench/RandomDynamic-v0",
]


@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_every_scenario_has_a_block_and_other_ids_get_the_default(algo):
    import yaml

    from baselines.config import CONFIG_DIR

    document = yaml.safe_load((CONFIG_DIR / f"{algo}.yml").read_text(encoding="utf-8"))
    assert set(SCENARIOS) <= set(document)
    default = load_hyperparameters(algo, "Pendulum-v1")
    for scenario in SCENARIOS:
        assert load_hyperparameters(algo, scenario) == default
    assert isinstance(default["policy_kwargs"], dict)  # a mapping, never a string to eval


def test_the_sac_variants_differ_only_in_their_replay_scheme():
    sac = load_hyperparameters("et-sac", "auvbench/SingleObstacle-v0")
    per = load_hyperparameters("et-sac-per", "auvbench/SingleObstacle-v0")
    ere = load_hyperparameters("et-sac-ere", "auvbench/SingleObstacle-v0")
    replay_keys = {"replay_buffer_kwargs", "train_freq", "gradient_steps"}
    for variant in (per, ere):
        assert {k: v for k, v in variant.items() if k not in replay_keys} == {
            k: v for k, v in sac.items() if k not in replay_keys
        }
    assert per["replay_buffer_kwargs"] == {"alpha": 0.6, "beta0": 0.4, "beta1": 1.0, "eps": 1e-6}
    assert ere["replay_buffer_kwargs"] == {"eta0": 0.996, "eta1": 1.0, "c_min": 5000}
    assert ere["train_freq"] == (1, "episode")
    assert ere["gradient_steps"] == -1


def test_a_misspelled_key_is_named(tmp_path):
    (tmp_path / "et-sac.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  learning_rat: 0.1\n")
    with pytest.raises(ValueError, match="unknown hyperparameter 'learning_rat' for SAC"):
        load_hyperparameters("et-sac", "Pendulum-v1", tmp_path)


def test_a_number_that_yaml_reads_as_a_string_is_refused(tmp_path):
    (tmp_path / "et-sac.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  learning_rate: 3e-4\n")
    with pytest.raises(ValueError, match="learning_rate = '3e-4' is read as a string"):
        load_hyperparameters("et-sac", "Pendulum-v1", tmp_path)


def test_a_file_without_default_block_is_refused(tmp_path):
    (tmp_path / "et-ppo.yml").write_text("Pendulum-v1:\n  policy: MlpPolicy\n")
    with pytest.raises(ValueError, match="'default' block"):
        load_hyperparameters("et-ppo", "CartPole-v1", tmp_path)


def test_an_unknown_method_is_named():
    with pytest.raises(ValueError, match=r"algo must be one of .* got 'et-td3'"):
        load_hyperparameters("et-td3", "Pendulum-v1")


def test_the_seed_belongs_to_the_command_line_not_the_config(tmp_path):
    (tmp_path / "et-sac.yml").write_text("default:\n  policy: MlpPolicy\n  n_timesteps: 10\n  seed: 3\n")
    with pytest.raises(ValueError, match=r"'seed' is set by baselines\.train"):
        load_hyperparameters("et-sac", "Pendulum-v1", tmp_path)
