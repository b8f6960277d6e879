"""Experiment configs: `base:` inheritance, the resolved env (EnvConfig) and the one gamma of env and algorithm."""

import inspect
import re

import pytest
import yaml
from stable_baselines3 import PPO, SAC

from aarb_env.episode.config import EnvConfig, make_config
from agents.config.experiment import SB3_GAMMA, ConfigError, load, parse
from agents.config.files import deep_merge, read_config
from agents.config.shipped import is_base, shipped_dir, shipped_names

PPO_MIN = {"env": {"id": "AARB/Bump-v2"}, "algo": {"name": "ppo"}}


def _write(path, data) -> None:
    path.write_text(yaml.safe_dump(data))


def test_deep_merge_merges_mappings_and_replaces_everything_else():
    base = {"a": {"x": 1, "y": [1, 2]}, "b": 1, "c": {"z": 0}}
    merged = deep_merge(base, {"a": {"y": [3]}, "b": None, "c": 5})
    assert merged == {"a": {"x": 1, "y": [3]}, "b": None, "c": 5}
    assert base == {"a": {"x": 1, "y": [1, 2]}, "b": 1, "c": {"z": 0}}  # the base is not modified


def test_a_config_inherits_its_base_relative_to_its_own_folder(tmp_path):
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub" / "parent.yaml", {**PPO_MIN, "env": {"id": "AARB/Bump-v2", "kwargs": {"setup": "setup2"}},
                                              "num_envs": 4, "policy": {"net_arch": [8, 8]}})
    _write(tmp_path / "child.yaml", {"base": "sub/parent.yaml", "env": {"kwargs": {"speed_kmh": 80.0}},
                                     "policy": {"net_arch": [16]}})
    _write(tmp_path / "grandchild.yaml", {"base": "child.yaml", "num_envs": 2})
    config = load(tmp_path / "grandchild.yaml")
    assert config.env.setup == "setup2" and config.env.speed_kmh == 80.0  # kwargs merged key by key
    assert config.policy.net_arch == [16] and config.num_envs == 2  # lists and numbers replaced
    assert config.name == "grandchild"
    assert "base" not in read_config(tmp_path / "grandchild.yaml")


def test_a_base_that_is_not_beside_the_file_is_taken_by_its_shipped_name(tmp_path):
    _write(tmp_path / "mine.yaml", {"base": "ppo_mixed_in_loop", "total_timesteps": 1234})
    config = load(tmp_path / "mine.yaml")
    shipped = load(shipped_dir() / "ppo_mixed_in_loop.yaml")
    assert config.total_timesteps == 1234
    assert {**config.to_dict(), "name": None, "total_timesteps": None} == \
        {**shipped.to_dict(), "name": None, "total_timesteps": None}


def test_a_missing_base_and_a_cycle_name_the_file(tmp_path):
    _write(tmp_path / "orphan.yaml", {"base": "nowhere.yaml"})
    with pytest.raises(ConfigError, match=re.escape(f"{tmp_path / 'orphan.yaml'}: base: 'nowhere.yaml': no such "
                                                    f"file ({tmp_path / 'nowhere.yaml'}) and no shipped config")):
        load(tmp_path / "orphan.yaml")
    _write(tmp_path / "a.yaml", {"base": "b.yaml"})
    _write(tmp_path / "b.yaml", {"base": "a.yaml"})
    with pytest.raises(ConfigError, match=r"b\.yaml: base: 'a\.yaml' makes a cycle "
                                          r"\(.*a\.yaml -> .*b\.yaml -> .*a\.yaml\)"):
        load(tmp_path / "a.yaml")
    _write(tmp_path / "self.yaml", {"base": "self.yaml"})
    with pytest.raises(ConfigError, match=r"self\.yaml: base: 'self\.yaml' makes a cycle"):
        load(tmp_path / "self.yaml")
    _write(tmp_path / "bad.yaml", {"base": ["a.yaml"]})
    with pytest.raises(ConfigError, match=r"bad\.yaml: base: \['a\.yaml'\]; allowed: a config file's path"):
        load(tmp_path / "bad.yaml")


def test_every_shipped_base_is_inherited_and_the_per_scenario_configs_are_differences():
    names = shipped_names()
    bases = [n for n in names if is_base(n)]
    assert bases
    texts = {n: (shipped_dir() / f"{n}.yaml").read_text() for n in names}
    for base in bases:
        assert any(f"base: {base}.yaml" in text for text in texts.values()), base
    for scenario in ("bank", "bump", "corner", "crown", "double_bump", "gust", "rough_road"):
        data = yaml.safe_load(texts[f"ppo_{scenario}"])
        assert data["base"] == "base_ppo.yaml" and "algo" not in data, scenario
        config = load(shipped_dir() / f"ppo_{scenario}.yaml")
        assert config.env.scenario == scenario and config.eval.scenarios == [scenario]


def test_the_resolved_config_is_fully_expanded_and_reads_back_the_same(tmp_path):
    config = load("configs/ppo_mixed_hands_off_preview.yaml")
    data = config.to_dict()
    assert "base" not in data
    assert data["env"]["kwargs"]["preview_s"] == 1.0 and data["env"]["kwargs"]["driver"] == "hands_off"
    assert data["algo"]["learning_rate"] == 1.0e-3  # from ppo_mixed_hands_off.yaml
    assert data["algo"]["n_epochs"] == 5  # from base_ppo.yaml
    again = parse(yaml.safe_load(yaml.safe_dump(data)), "config.yaml")
    assert again.env == config.env and again.to_dict() == data


def test_the_env_is_resolved_once_from_the_id_defaults_and_the_kwargs():
    config = parse({**PPO_MIN, "env": {"id": "AARB/Bump-v2", "kwargs": {"fidelity": "full", "preview_s": 0.5}}})
    assert isinstance(config.env, EnvConfig)
    assert (config.env.scenario, config.env.driver) == ("bump", "hands_off")  # the ID's defaults
    assert (config.env.fidelity, config.env.preview_s) == ("full", 0.5)
    with pytest.raises(ConfigError, match=r"<dict>: env\.kwargs: speed_kmh=500 is out of range"):
        parse({**PPO_MIN, "env": {"id": "AARB/Bump-v2", "kwargs": {"speed_kmh": 500}}})


def test_sb3_gamma_is_stable_baselines3_default():
    for cls in (PPO, SAC):
        assert inspect.signature(cls.__init__).parameters["gamma"].default == SB3_GAMMA


@pytest.mark.parametrize("env_gamma, algo_gamma, expected", [
    (None, None, SB3_GAMMA),    # neither: SB3's default for both
    (None, 0.97, 0.97),         # the env takes the algorithm's
    (0.98, None, 0.98),         # the algorithm takes the env's
    (0.995, 0.995, 0.995),      # both, the same
])
def test_env_and_algorithm_share_one_gamma(env_gamma, algo_gamma, expected):
    data = {"env": {"id": "AARB/Bank-v2", "kwargs": {} if env_gamma is None else {"gamma": env_gamma}},
            "algo": {"name": "sac", **({} if algo_gamma is None else {"gamma": algo_gamma})}}
    config = parse(data)
    assert config.env.gamma == expected and config.algo.params["gamma"] == expected
    assert make_config().gamma != SB3_GAMMA  # so the case (None, None) tests a choice, not the env's default


def test_different_env_and_algorithm_gammas_are_an_error_naming_both():
    data = {"env": {"id": "AARB/Bank-v2", "kwargs": {"gamma": 0.995}}, "algo": {"name": "sac", "gamma": 0.99}}
    with pytest.raises(ConfigError, match=r"x\.yaml: env\.kwargs\.gamma: 0\.995 differs from algo\.gamma 0\.99"):
        parse(data, "x.yaml")
    with pytest.raises(ConfigError, match=r"algo\.gamma: the env takes the algorithm's gamma \(env\.kwargs\.gamma is "
                                          r"not set\): gamma=1\.0 is out of range"):
        parse({**PPO_MIN, "algo": {"name": "ppo", "gamma": 1.0}}, "x.yaml")


def test_the_shipped_sac_configs_now_price_termination_with_their_gamma():
    for name in ("sac_mixed_in_loop", "sac_mixed_hands_off"):
        config = load(shipped_dir() / f"{name}.yaml")
        assert config.env.gamma == config.algo.params["gamma"] == 0.99


def test_a_shipped_base_alone_says_it_is_a_base():
    with pytest.raises(ConfigError, match=r"env\.id: missing \(required\) \(base_ppo\.yaml is a base, a partial "
                                          r"config: train a config that names it with 'base: base_ppo\.yaml'\)"):
        load(shipped_dir() / "base_ppo.yaml")


def test_a_bias_free_actor_needs_an_odd_activation():
    from agents.config.experiment import parse

    data = {"name": "x", "env": {"id": "AARB/Bump-v2"}, "algo": {"name": "ppo"},
            "policy": {"activation": "relu", "actor_bias": False}}
    with pytest.raises(ConfigError, match=r"policy.actor_bias: false needs an odd activation \['tanh'\].*'relu'"):
        parse(data)
    data["policy"]["activation"] = "tanh"
    assert parse(data).policy.actor_bias is False


def test_the_old_normalize_key_names_its_new_name():
    data = {"name": "x", "env": {"id": "AARB/Bump-v2"}, "algo": {"name": "ppo"}, "normalize": {"reward": True}}
    with pytest.raises(ConfigError, match=r"normalize: is now `vec_normalize`"):
        parse(data)
    del data["normalize"]
    data["vec_normalize"] = {"reward": True}
    assert parse(data).vec_normalize_reward is True
