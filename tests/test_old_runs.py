"""Runs saved by aarb-gym 0.1.0 (tests/data/runs_0_1_0: a PPO with the bias-free policy and a preview encoder, a
SAC with observation normalisation; their config.yaml and best model as that release wrote them) still load and
act as they did: stable-baselines3 pickled their policy classes by the import path of that release."""

import json
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import PPO, SAC

from agents.evaluation.policy_specs import parse_policy
from agents.training.policy import AgentPolicy

RUNS = Path(__file__).parent / "data" / "runs_0_1_0"
EXPECTED = json.loads((RUNS / "expected_actions.json").read_text())


@pytest.mark.parametrize("run, model_class", [("ppo_mixed_hands_off_preview", PPO), ("sac_mixed_in_loop", SAC)])
def test_a_run_of_the_previous_release_loads_and_acts_as_it_did(run, model_class):
    policy = AgentPolicy.load(RUNS / run)
    assert type(policy.model) is model_class  # the class of the run's own algo.name
    expected = EXPECTED[run]
    observations = np.random.default_rng(0).standard_normal((5, expected["observation_dim"])).astype(np.float32)
    actions, _ = policy.predict(observations)
    np.testing.assert_allclose(actions.ravel(), expected["actions"], rtol=0, atol=1e-6)


def test_a_run_of_the_previous_release_enters_an_evaluation():
    spec = parse_policy(f"old={RUNS / 'ppo_mixed_hands_off_preview'}")
    assert spec.is_agent and spec.runs[0].env.preview_s == 1.0 and spec.runs[0].env.driver == "hands_off"
