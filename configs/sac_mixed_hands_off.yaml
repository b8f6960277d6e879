# SAC on the mixed distribution, driver out of the loop.
env:
  id: AARB/Mixed-v0
  kwargs: {driver: hands_off, setup: setup1, fidelity: design}
algo:
  name: sac
  learning_rate: 3.0e-4
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 512
  tau: 0.005
  gamma: 0.995
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
policy: {net_arch: [64, 64], activation: relu, log_std_init: -2.0}
num_envs: 16
normalize: {observation: false, reward: false}
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
total_timesteps: 300000
eval:
  every_steps: 50000
  episodes: 1
  # bank and corner hands off are beyond the bar's authority in this model (see README): not scored here
  scenarios: [bump, double_bump, gust, rough_road]
  baselines: [passive, lqr, lqi]
  figure_scenario: bump
