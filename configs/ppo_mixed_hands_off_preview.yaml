# PPO that sees 1 s of road ahead (the rival of preview_lqr), driver out of the loop.
env:
  id: AARB/Mixed-v0
  kwargs: {driver: hands_off, setup: setup1, fidelity: design, preview_s: 1.0}
algo:
  name: ppo
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true          # smooth (state-dependent) exploration: white noise pays the torque-rate price
  sde_sample_freq: 8
policy: {net_arch: [64, 64], activation: tanh, log_std_init: -2.0}
num_envs: 64
normalize: {observation: false, reward: false}
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
total_timesteps: 2000000
eval:
  every_steps: 100000
  episodes: 1
  # bank and corner hands off are beyond the bar's authority in this model (see README): not scored here
  scenarios: [bump, double_bump, gust, rough_road]
  baselines: [passive, lqr, lqi, preview_lqr]
  figure_scenario: bump
