# SAC on the mixed distribution, lane-keeping driver in the loop.
# Measured with the frictionless steering of earlier versions (design fidelity, setup1, 8 envs, 2-core CPU alone: ~1 k env-steps/s, ~48 s for 40 k steps with
# 5 evaluations): best score 1.38 (seed 0, at 20 k) and 1.37 (seed 1, at 30 k) vs passive 1.96, LQR 2.51;
# with more steps the bump gains overgrow (4-50 by 60-80 k), so the best model is the one kept.
env:
  id: AARB/Mixed-v2
  # normalize_floor: as PPO's (passive cost + 0.001 per second), so small bumps are not amplified thousands of times
  kwargs: {driver: in_loop, setup: setup1, fidelity: design, normalize_floor: 0.001}
algo:
  name: sac
  learning_rate: 3.0e-5    # 1e-4 and 3e-4 saturate the bar or overgrow the bump gains within 20-40 k steps
  buffer_size: 1000000
  learning_starts: 0       # SB3's warm-up draws uniform actions in [-1, 1]: a torque-rate price ~1000x passive
  batch_size: 512
  tau: 0.005
  gamma: 0.99             # the env's termination price r_min / (1 - gamma) takes the same gamma
  # one rollout = train_freq steps; SB3 resamples the gSDE noise matrix at every rollout, so train_freq 1 is
  # white noise (which pays the torque-rate price); 16 steps hold it for 0.16 s
  train_freq: 16
  gradient_steps: 16
  use_sde: true
  sde_sample_freq: -1
  # the rewards are ~1e-3 per step (an episode's cost / the passive one's): 'auto' starts at 1 and the entropy
  # bonus swamps them; a small fixed coefficient on the normalised reward
  ent_coef: 1.0e-3
policy:
  net_arch: [64, 64]
  activation: tanh
  log_std_init: -3.0
  actor_bias: false        # odd actor: zero state -> zero torque
  # PPO's slow subset without previous_action: an odd SAC actor with a gain near 1 on its previous action
  # (what the torque-rate price favours step by step) holds and accumulates torque, and saturates the bar
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque]
num_envs: 8
vec_normalize: {observation: false, reward: true}
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
total_timesteps: 40000
eval:
  every_steps: 10000       # the good window is narrow (20-30 k steps): evaluate often, the best model is kept
  episodes: 1
  scenarios: [bump, double_bump, bank, corner]
  baselines: [passive, lqr, lqi]
  figure_scenario: bank
