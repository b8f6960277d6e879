"""Training a learned agent from an experiment config: the fleet as an SB3 VecEnv (``vec_env``), the network's
view of the observation and the road preview (``features``), residual RL on a classical controller
(``residual``), DAgger's imitation of the clairvoyant (``imitation``), the callbacks that validate, select and
checkpoint (``callbacks``), the run itself (``train``) and a trained run as a policy (``policy``)."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "callbacks": ["CriticWarmup", "EvaluationCallback", "ManifestCheckpointCallback", "actor_parameters"],
    "features": [
        "ObservationSubset", "OddActorCriticPolicy", "OddSACPolicy", "PreviewEncoder", "cosine_basis",
        "features_extractor", "observation_indices", "odd_policy",
    ],
    "imitation": ["Teacher", "actor_mean", "fit"],
    "policy": ["AgentPolicy", "run_algorithm", "run_config_file"],
    "residual": ["ResidualPolicy", "ResidualVecEnv", "on_base", "zero_action_head"],
    "train": ["load_checkpoint", "make_env", "make_model", "resume", "train_file", "train_in"],
    "vec_env": ["FleetVecEnv", "fidelity_cars"],
})
