"""The learning algorithms, one table: each name a config's ``algo.name`` may take, the stable-baselines3 class
its model is, the hyperparameters a config may set (type and range) and how a run of it is trained. The config
parser, training, checkpoint loading and ``AgentPolicy.load`` all read it; a name is decided here only.
SB3 is imported when a model class is first asked for, not with this module."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

NUMBER = (int, float)


@dataclass(frozen=True)
class Algorithm:
    name: str
    model: str
    """The stable-baselines3 class of the model, as ``module:Class``."""
    params: dict
    """The hyperparameters a config may set: {key: (type or types, low, high)} (None, None: no range)."""
    defaults: dict = field(default_factory=dict)
    """Values of ``params`` that differ from the SB3 class's own defaults (or that it has not)."""
    imitation: bool = False
    """True: trained by imitation of the clairvoyant (``agents.training.imitation``), then optionally fine-tuned by
    ``finetune``'s algorithm; its observations are aggregated, so they cannot be normalised as it drives, and it
    learns the whole action (no residual)."""
    finetune: str | None = None
    """The algorithm of ``algo.finetune`` after the imitation (None: no fine-tuning)."""
    policy_params: tuple = ()
    """Keys of ``params`` that configure the policy network (its ``policy_kwargs``), not the model."""
    recurrent: bool = False
    """True: the policy keeps a memory (an LSTM), carried per car by ``predict``'s state."""

    def model_class(self):
        """The stable-baselines3 class (imported now)."""
        module, name = self.model.split(":")
        return getattr(importlib.import_module(module), name)


PPO_PARAMS = {
    "learning_rate": (NUMBER, 1e-7, 1.0), "n_steps": (int, 8, 100_000), "batch_size": (int, 8, 1_000_000),
    "n_epochs": (int, 1, 100), "gamma": (NUMBER, 0.0, 1.0), "gae_lambda": (NUMBER, 0.0, 1.0),
    "clip_range": (NUMBER, 0.0, 10.0), "ent_coef": (NUMBER, 0.0, 1.0), "vf_coef": (NUMBER, 0.0, 10.0),
    "max_grad_norm": (NUMBER, 0.0, 100.0), "target_kl": (NUMBER + (type(None),), 0.0, 10.0),
    "use_sde": (bool, None, None), "sde_sample_freq": (int, -1, 100_000),
}
"""The hyperparameters a PPO config may set (RecurrentPPO takes them too)."""

ALGORITHMS: dict[str, Algorithm] = {
    "ppo": Algorithm("ppo", "stable_baselines3:PPO", dict(PPO_PARAMS)),
    # RecurrentPPO (sb3-contrib): PPO with an LSTM before the actor's and the critic's layers, for observations that
    # do not hold the state (production sensors, the road preview); lstm_hidden_size is the LSTM's width.
    "recurrent_ppo": Algorithm("recurrent_ppo", "sb3_contrib:RecurrentPPO", {
        **PPO_PARAMS, "lstm_hidden_size": (int, 1, 4096),
    }, defaults={"lstm_hidden_size": 64}, policy_params=("lstm_hidden_size",), recurrent=True),
    "sac": Algorithm("sac", "stable_baselines3:SAC", {
        "learning_rate": (NUMBER, 1e-7, 1.0), "buffer_size": (int, 100, 100_000_000),
        "learning_starts": (int, 0, 100_000_000), "batch_size": (int, 8, 1_000_000), "tau": (NUMBER, 0.0, 1.0),
        "gamma": (NUMBER, 0.0, 1.0), "train_freq": (int, 1, 100_000), "gradient_steps": (int, -1, 100_000),
        "ent_coef": ((str,) + NUMBER, 0.0, 10.0), "target_entropy": ((str,) + NUMBER, -100.0, 100.0),
        "use_sde": (bool, None, None), "sde_sample_freq": (int, -1, 100_000),
    }),
    # DAgger (Ross, Gordon & Bagnell 2011) trains a PPO policy's actor, which PPO can fine-tune. Its defaults: env
    # steps per car per iteration (700: one 7 s episode at 100 Hz), the expert's share beta_i = beta_decay^i at
    # iteration i, the Gaussian noise added to the driven action (normalised torque units: DART, Laskey et al.
    # 2017), and the regression's epochs over the aggregated data per iteration, minibatch size and Adam rate.
    "dagger": Algorithm("dagger", "stable_baselines3:PPO", {
        "rollout_steps": (int, 8, 100_000), "beta_decay": (NUMBER, 0.0, 1.0), "action_noise": (NUMBER, 0.0, 2.0),
        "epochs": (int, 1, 10_000), "batch_size": (int, 8, 1_000_000), "learning_rate": (NUMBER, 1e-7, 1.0),
        "gamma": (NUMBER, 0.0, 1.0),
    }, defaults={"rollout_steps": 700, "beta_decay": 0.5, "action_noise": 0.05, "epochs": 10, "batch_size": 4096,
                 "learning_rate": 1e-3}, imitation=True, finetune="ppo"),
}


def algorithm(name: str) -> Algorithm:
    """The algorithm called ``name``; ValueError naming the known ones otherwise."""
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; allowed: {sorted(ALGORITHMS)}")
    return ALGORITHMS[name]


def model_classes() -> list:
    """Every distinct stable-baselines3 class of the table, in its order."""
    return list(dict.fromkeys(a.model_class() for a in ALGORITHMS.values()))


__all__ = ["ALGORITHMS", "Algorithm", "algorithm", "model_classes"]
