name: sac_mixed_in_loop
env:
  id: AARB/Mixed-v0
  kwargs:
    scenario: mixed
    vehicle: sedan
    setup: setup1
    driver: in_loop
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
    preview_s: 0.0
    normalize: null
    normalize_floor: 0.001
    gamma: 0.99
    driver_delay_s: 0.2
    info_signals: true
    backend: numba
algo:
  name: sac
  learning_rate: 3.0e-05
  buffer_size: 200
  learning_starts: 16
  batch_size: 16
  tau: 0.005
  gamma: 0.99
  train_freq: 16
  gradient_steps: 16
  ent_coef: 0.001
  use_sde: true
  sde_sample_freq: -1
policy:
  net_arch:
  - 4
  activation: tanh
  log_std_init: -3.0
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
num_envs: 2
vec_normalize:
  observation: false
  reward: true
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
