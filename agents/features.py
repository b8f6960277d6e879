"""The import path of the policy classes as runs saved by aarb-gym 0.1.0 pickled them (stable-baselines3 stores a
model's ``policy_class`` and ``features_extractor_class`` by import path): kept so that those runs still load.
New code imports ``agents.training``."""

from agents.training.features import ObservationSubset, OddActorCriticPolicy, OddSACPolicy, PreviewEncoder

__all__ = ["ObservationSubset", "OddActorCriticPolicy", "OddSACPolicy", "PreviewEncoder"]
