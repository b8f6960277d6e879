"""The native vector env: Gymnasium's make_vec, next-step autoreset, and the same numbers as scalar envs."""

import gymnasium as gym
import numpy as np
import pytest

from aarb_env.envs.vector import AARBVectorEnv


def test_make_vec_returns_the_native_vector_env():
    envs = gym.make_vec("AARB/Bump-v2", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(envs.unwrapped, AARBVectorEnv)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (4, 15) and obs.dtype == np.float32
    obs, reward, terminated, truncated, info = envs.step(np.zeros((4, 1), dtype=np.float32))
    assert reward.shape == terminated.shape == truncated.shape == (4,)
    assert info["signals"]["roll"].shape == (4,)


@pytest.mark.parametrize("env_id, kwargs", [
    ("AARB/Mixed-v2", {}),
    ("AARB/DoubleBump-v2", {"fidelity": "nonlinear", "sensor_noise": 0.02}),
    ("AARB/Bank-v2", {"driver": "hands_off", "preview_s": 0.5}),  # terminations mid-run
])
@pytest.mark.slow
def test_vector_env_matches_scalar_envs_across_autoresets(env_id, kwargs):
    n, steps = 3, 1300  # longer than an episode: every car autoresets at least once
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, n, 1)).astype(np.float32)
    vec = AARBVectorEnv(num_envs=n, **{**gym.spec(env_id).kwargs, **kwargs})
    scalars = [gym.make(env_id, **kwargs) for _ in range(n)]
    obs_v, _ = vec.reset(seed=100)
    obs_s = [env.reset(seed=100 + i)[0] for i, env in enumerate(scalars)]
    np.testing.assert_allclose(obs_v, np.stack(obs_s), rtol=0, atol=1e-10)
    restart = np.zeros(n, dtype=bool)
    resets = 0
    for t in range(steps):
        obs_v, reward_v, term_v, trunc_v, _ = vec.step(actions[t])
        for i, env in enumerate(scalars):
            if restart[i]:  # next-step autoreset: this step starts the next episode
                obs, reward, term, trunc = env.reset()[0], 0.0, False, False
                resets += 1
            else:
                obs, reward, term, trunc, _ = env.step(actions[t, i])
            np.testing.assert_allclose(obs_v[i], obs, rtol=0, atol=1e-10)
            assert reward_v[i] == pytest.approx(reward, rel=1e-10, abs=1e-12)
            assert (term_v[i], trunc_v[i]) == (term, trunc)
        restart = term_v | trunc_v
    assert resets >= n


def test_vector_env_rejects_what_it_cannot_do():
    with pytest.raises(ValueError, match=r"num_envs=0; allowed: an integer >= 1"):
        AARBVectorEnv(num_envs=0)
    envs = AARBVectorEnv(num_envs=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        envs.step(np.array([[0.0], [np.inf]], dtype=np.float32))


def test_reset_options_choose_a_scenario_per_car():
    envs = gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point")
    obs, _ = envs.reset(seed=0, options={"scenario": ["bank", "crown"]})
    for car, name in enumerate(("bank", "crown")):
        own, _ = gym.make("AARB/Bump-v2").reset(seed=car, options={"scenario": name})
        assert np.array_equal(obs[car], own)
    with pytest.raises(ValueError, match="got 1 scenarios for 2 cars"):
        envs.reset(options={"scenario": ["bank"]})
