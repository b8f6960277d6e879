# rl-zoo3 hyperparameters of PPO on the AARB environments (`python -m rl_zoo3.train --algo ppo
# --env AARB/Bump-v2 --gym-packages aarb_env --conf-file hyperparams/ppo.yml`).
# From configs/base_ppo.yaml with the per-scenario configs/ppo_<scenario>.yaml (Bump-v1 ... Gust-v1) and
# configs/ppo_mixed_in_loop.yaml (Mixed-v1). n_timesteps is the config's total_timesteps, n_envs its num_envs.
# env_kwargs holds the env's gamma (it prices an early termination as r_min / (1 - gamma)), equal to the
# algorithm's gamma, and only those env settings that differ from the ID's defaults (aarb_env/registration.py).
# If you pass --env-kwargs on the command line, it replaces this env_kwargs whole: repeat gamma there.
# rl-zoo3 evaluates policy_kwargs in its own namespace (nn is torch.nn; importlib brings in agents.training.features).
# One entry per ID: the configs that train Mixed-v1 with other env settings (ppo_mixed_hands_off*.yaml,
# ppo_production_*.yaml, ppo_robust_*.yaml) are not here; the robust ones' fidelity mix belongs to our batched
# vector env and has no rl-zoo3 equivalent.

# configs/base_ppo.yaml + configs/ppo_bump.yaml
AARB/Bump-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_double_bump.yaml
AARB/DoubleBump-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_bank.yaml
AARB/Bank-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_crown.yaml
AARB/Crown-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_corner.yaml
AARB/Corner-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_rough_road.yaml
AARB/RoughRoad-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_gust.yaml
AARB/Gust-v2:
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-2.0)"
  env_kwargs: {gamma: 0.995}

# configs/base_ppo.yaml + configs/ppo_mixed_in_loop.yaml: the network sees the slow entries of the observation
# only (agents.training.features.ObservationSubset; indices 4, 6-14 of the env's 15: roll, v_y, yaw_rate, yaw_rate_ref,
# yaw_rate_error_integral, lateral_deviation, heading, steering_wheel_angle, steering_wheel_torque,
# previous_action), the env still observes every state
AARB/Mixed-v2:
  n_envs: 64
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: false
  learning_rate: !!float 3e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-3.0, features_extractor_class=importlib.import_module('agents.training.features').ObservationSubset, features_extractor_kwargs=dict(indices=[4, 6, 7, 8, 9, 10, 11, 12, 13, 14]))"
  env_kwargs: {normalize_floor: 0.001, gamma: 0.995}
