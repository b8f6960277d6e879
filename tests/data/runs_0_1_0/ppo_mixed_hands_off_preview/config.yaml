name: ppo_mixed_hands_off_preview
env:
  id: AARB/Mixed-v0
  kwargs:
    scenario: mixed
    vehicle: sedan
    setup: setup1
    driver: hands_off
    fidelity: design
    speed_kmh: 100.0
    control_hz: 100.0
    reward: null
    observation:
    - z
    - z_dot
    - pitch
    - pitch_rate
    - roll
    - roll_rate
    - v_y
    - yaw_rate
    - yaw_rate_ref
    - yaw_rate_error_integral
    - lateral_deviation
    - heading
    - steering_wheel_angle
    - steering_wheel_torque
    - previous_action
    randomize: {}
    sensor_noise: 0.0
    sensors: full_state
    max_roll_torque: null
    preview_s: 1.0
    normalize: null
    normalize_floor: 0.001
    gamma: 0.995
    driver_delay_s: 0.2
    info_signals: true
    backend: numba
algo:
  name: ppo
  learning_rate: 0.001
  n_steps: 16
  batch_size: 32
  n_epochs: 1
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 8
policy:
  net_arch:
  - 4
  activation: tanh
  log_std_init: -2.0
  actor_bias: false
  observation:
  - roll
  - v_y
  - yaw_rate
  - yaw_rate_ref
  - yaw_rate_error_integral
  - lateral_deviation
  - heading
  - steering_wheel_angle
  - steering_wheel_torque
  - previous_action
  - preview
  preview_encoder:
    kind: basis
    size: 4
num_envs: 2
vec_normalize:
  observation: false
  reward: false
total_timesteps: 64
seed: 0
output_dir: /tmp/fixture
checkpoint_every_steps: 32
critic_warmup_steps: 0
eval:
  every_steps: 32
  episodes: 1
  scenarios:
  - bump
  baselines:
  - passive
  figure_scenario: bump
  validation_episodes: 2
  patience: 0
