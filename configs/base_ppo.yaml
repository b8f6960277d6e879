# The PPO settings the ppo_*.yaml configs share (a base: each names it with `base:` and sets its env and evaluation).
env:
  kwargs: {driver: in_loop, setup: setup1, fidelity: design}
algo:
  name: ppo
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995           # the env's termination price r_min / (1 - gamma) takes the same gamma
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true          # smooth (state-dependent) exploration: white noise pays the torque-rate price
  sde_sample_freq: 8
policy: {net_arch: [64, 64], activation: tanh, log_std_init: -2.0}
num_envs: 64
vec_normalize: {observation: false, reward: false}
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
total_timesteps: 1000000
eval:
  every_steps: 50000
  episodes: 1
  baselines: [passive, lqr, lqi]
