# PPO on the mixed distribution, lane-keeping driver in the loop.
# Design fidelity here; trained on design it is 4-7x the floor on nonlinear bumps. `--set
# env.kwargs.fidelity=nonlinear` (as aarb bench does; ~8 k env-steps/s): with the frictionless steering of
# earlier versions best score 1.28 at 0.75 M steps, and
# it transfers to design and full (1.3-1.5 on the bumps, LQI 1.9-4.0).
env:
  id: AARB/Mixed-v0
  # normalize_floor: the normaliser is the passive cost + 0.001 per second (a constant 10 % torque's cost),
  # so that a small bump's cost is not amplified thousands of times (see aarb_env/fleet.py)
  kwargs: {driver: in_loop, setup: setup1, fidelity: design, normalize_floor: 0.001}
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
policy:
  net_arch: [64, 64]
  activation: tanh
  log_std_init: -3.0
  # the network sees the slow signals only: no heave/pitch (the bar cannot move them) and no roll rate
  # (a gain on it pays the torque-rate price on every bump); the env still observes every state (baselines)
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action]
num_envs: 64
normalize: {observation: false, reward: false}
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
total_timesteps: 1500000   # about 90 s on a 2-core CPU
eval:
  every_steps: 250000
  episodes: 1
  scenarios: [bump, double_bump, bank, corner]
  baselines: [passive, lqr, lqi]
  figure_scenario: bank
