"""Versioned env IDs: the current dynamics are -v2; a former version raises Gymnasium's deprecation error naming
the current one, a config to train refuses it, a saved run's config still reads (its model drives v2), and the
envs' docstrings end with the version history."""

import gymnasium
import pytest

import aarb_env
from aarb_env.envs.env import AARBEnv
from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.registration import ENV_IDS, VERSION, VERSION_HISTORY, env_id_of, former_id
from agents.config.experiment import ConfigError, parse
from agents.envspec import resolve_env


def test_every_id_is_the_current_version_and_registered():
    assert VERSION == max(VERSION_HISTORY)
    assert all(env_id.endswith(f"-v{VERSION}") and env_id in gymnasium.registry for env_id in ENV_IDS)
    assert env_id_of("bump") == "AARB/Bump-v2" and env_id_of("mixed") == "AARB/Mixed-v2"
    with pytest.raises(ValueError, match="no env ID has scenario 'ice'"):
        env_id_of("ice")


def test_a_former_version_raises_gymnasiums_deprecation_naming_the_current_one():
    for former in ("AARB/Bump-v0", "AARB/Bump-v1"):
        with pytest.raises(gymnasium.error.DeprecatedEnv, match="Please use `AARB/Bump-v2`"):
            gymnasium.make(former)
    assert former_id("AARB/Mixed-v0") == former_id("AARB/Mixed-v1") == "AARB/Mixed-v2"
    assert former_id("AARB/Mixed-v2") is None and former_id("CartPole-v0") is None


def test_a_config_to_train_refuses_a_former_id_and_a_saved_run_reads_it():
    config = {"env": {"id": "AARB/Bump-v1"}, "algo": {"name": "ppo"}, "total_timesteps": 1000}
    with pytest.raises(ConfigError, match="env.id: 'AARB/Bump-v1' is a former version.*use 'AARB/Bump-v2'"):
        parse(config)
    assert parse(config, saved_run=True).env_id == "AARB/Bump-v2"
    with pytest.raises(ValueError, match="is a former version.*'AARB/Corner-v2'"):
        resolve_env("AARB/Corner-v0", {})


@pytest.mark.parametrize("env_class", [AARBEnv, AARBVectorEnv])
def test_the_envs_docstrings_end_with_the_version_history(env_class):
    module = __import__(env_class.__module__, fromlist=["_"])
    text = module.__doc__
    tail = text[text.index("Versions"):]
    assert all(f"v{version}" in tail for version in VERSION_HISTORY)
    assert aarb_env.__version__.rsplit(".", 1)[0] in tail  # the release of the current version
