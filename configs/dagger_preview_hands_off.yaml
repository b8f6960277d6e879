# Imitation of the clairvoyant optimum (DAgger with DART's action noise, agents/training/imitation.py), driver out of
# the loop, seeing 1 s of road ahead. Trained on the mixed distribution of the design model; aarb bench trains
# it on `full` (linear, as fast). The network is a PPO policy's actor, so `algo.finetune` can go on with PPO.
name: dagger_preview_hands_off
env:
  id: AARB/Mixed-v2
  kwargs: {driver: hands_off, setup: setup1, fidelity: design, preview_s: 1.0, normalize_floor: 0.001}
algo:
  name: dagger
  gamma: 0.995            # the env's termination price and a fine-tuning PPO's discount
  rollout_steps: 700      # per car and iteration: one 7 s episode at 100 Hz
  beta_decay: 0.5         # the teacher drives 1, 1/2, 1/4, ... of the steps
  action_noise: 0.05      # DART: the data covers the states around the teacher's path
  epochs: 10
  batch_size: 4096
  learning_rate: 1.0e-3
policy:
  net_arch: [64, 64]
  activation: tanh
  actor_bias: false       # odd: a learned steady torque drifts a hands-off car out of its lane
  log_std_init: -2.0
  # the road preview projected on 4 cosine functions per side (mean, slope, curvature, ...)
  preview_encoder: {kind: basis, size: 4}
  # no previous_action: a copy of the teacher's last torque fits its labels and explains nothing (copycat)
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, preview]
num_envs: 64
total_timesteps: 448000   # 10 iterations
seed: 0
output_dir: runs
checkpoint_every_steps: 200000
eval:
  every_steps: 44800
  scenarios: [bump, double_bump, bank, corner]
  baselines: [passive, lqr, lqi, preview_lqr]
  figure_scenario: bump
