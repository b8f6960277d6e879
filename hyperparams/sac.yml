# rl-zoo3 hyperparameters of SAC on the AARB environments (`python -m rl_zoo3.train --algo sac
# --env AARB/Mixed-v2 --gym-packages aarb_env --conf-file hyperparams/sac.yml`).
# From configs/sac_mixed_in_loop.yaml (Mixed-v1), the only SAC settings we tuned. The single-scenario IDs
# (Bump-v1 ... Gust-v1), which no SAC config of ours trains on, take the same algorithm and policy settings
# untuned, on their IDs' own env defaults.
# n_timesteps is the config's total_timesteps, n_envs its num_envs; normalize is its vec_normalize (rewards
# only; rl-zoo3 gives VecNormalize the algorithm's gamma). env_kwargs holds the env's gamma (it prices an early
# termination as r_min / (1 - gamma)), equal to the algorithm's gamma, and only those env settings that differ
# from the ID's defaults (aarb_env/registration.py).
# If you pass --env-kwargs on the command line, it replaces this env_kwargs whole: repeat gamma there
# (sac_mixed_hands_off.yaml: --env-kwargs driver:"'hands_off'" normalize_floor:0.001 gamma:0.99).
# rl-zoo3 evaluates policy_kwargs in its own namespace (nn is torch.nn; importlib brings in agents.training.features).
# The policy has a bias-free actor (agents.training.features.OddSACPolicy) and sees the slow entries of the observation
# only (agents.training.features.ObservationSubset; indices 4, 6-13 of the env's 15: roll, v_y, yaw_rate, yaw_rate_ref,
# yaw_rate_error_integral, lateral_deviation, heading, steering_wheel_angle, steering_wheel_torque); the env
# still observes every state.

# configs/sac_mixed_in_loop.yaml
AARB/Mixed-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {normalize_floor: 0.001, gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on bump
AARB/Bump-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on double_bump
AARB/DoubleBump-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on bank
AARB/Bank-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on crown
AARB/Crown-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on corner
AARB/Corner-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on rough_road
AARB/RoughRoad-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}

# configs/sac_mixed_in_loop.yaml's settings, untuned on gust
AARB/Gust-v2:
  n_envs: 8
  n_timesteps: !!float 4e4
  policy: 'agents.training.features.OddSACPolicy'
  normalize: "dict(norm_obs=False, norm_reward=True)"
  learning_rate: !!float 3e-5
  buffer_size: 1000000
  learning_starts: 0
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  ent_coef: 0.001
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13]))"
  env_kwargs: {gamma: 0.99}
