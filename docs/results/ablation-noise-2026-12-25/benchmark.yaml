source: /tmp/x/noise.yaml
quick: false
suite:
  scenarios:
  - bump
  - double_bump
  - bank
  - corner
  setups:
  - setup1
  drivers:
  - hands_off
  fidelities:
  - design
  - full
  seeds:
  - 0
  - 1
  - 2
  policies:
  - passive
  - lqr
  - lqi
  - preview_lqr
  - clairvoyant
  env:
    preview_s: 1.0
    sensor_noise: 0.002
  heldout: 12
  vehicles:
  - large_suv
workers: 2
seeds:
- 0
- 1
- 2
- 3
- 4
tune:
- lqr
- preview_lqr
validation:
  episodes: 32
  seed: null
trainings:
- label: residual_std_kl_lin_noise
  name: residual_std_kl_lin_noise_hands_off_setup1_s0
  seed: 0
  source: configs/residual_ppo_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: lin_3e-4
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
      residual: preview_lqr
      preview_encoder:
        kind: basis
        size: 4
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 0
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: residual_std_kl_lin_noise_hands_off_setup1_s0
- label: residual_std_kl_lin_noise
  name: residual_std_kl_lin_noise_hands_off_setup1_s1
  seed: 1
  source: configs/residual_ppo_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: lin_3e-4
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
      residual: preview_lqr
      preview_encoder:
        kind: basis
        size: 4
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 1
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: residual_std_kl_lin_noise_hands_off_setup1_s1
- label: residual_std_kl_lin_noise
  name: residual_std_kl_lin_noise_hands_off_setup1_s2
  seed: 2
  source: configs/residual_ppo_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: lin_3e-4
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
      residual: preview_lqr
      preview_encoder:
        kind: basis
        size: 4
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 2
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: residual_std_kl_lin_noise_hands_off_setup1_s2
- label: residual_std_kl_lin_noise
  name: residual_std_kl_lin_noise_hands_off_setup1_s3
  seed: 3
  source: configs/residual_ppo_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: lin_3e-4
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
      residual: preview_lqr
      preview_encoder:
        kind: basis
        size: 4
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 3
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: residual_std_kl_lin_noise_hands_off_setup1_s3
- label: residual_std_kl_lin_noise
  name: residual_std_kl_lin_noise_hands_off_setup1_s4
  seed: 4
  source: configs/residual_ppo_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: lin_3e-4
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
      residual: preview_lqr
      preview_encoder:
        kind: basis
        size: 4
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 4
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: residual_std_kl_lin_noise_hands_off_setup1_s4
- label: ppo_std_kl_noise
  name: ppo_std_kl_noise_hands_off_setup1_s0
  seed: 0
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.001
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 0
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 2000000
    eval:
      every_steps: 500000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: ppo_std_kl_noise_hands_off_setup1_s0
- label: ppo_std_kl_noise
  name: ppo_std_kl_noise_hands_off_setup1_s1
  seed: 1
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.001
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 1
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 2000000
    eval:
      every_steps: 500000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: ppo_std_kl_noise_hands_off_setup1_s1
- label: ppo_std_kl_noise
  name: ppo_std_kl_noise_hands_off_setup1_s2
  seed: 2
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.001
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 2
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 2000000
    eval:
      every_steps: 500000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: ppo_std_kl_noise_hands_off_setup1_s2
- label: ppo_std_kl_noise
  name: ppo_std_kl_noise_hands_off_setup1_s3
  seed: 3
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.001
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 3
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 2000000
    eval:
      every_steps: 500000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: ppo_std_kl_noise_hands_off_setup1_s3
- label: ppo_std_kl_noise
  name: ppo_std_kl_noise_hands_off_setup1_s4
  seed: 4
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        sensor_noise: 0.002
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.001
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
      target_kl: 0.02
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.5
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
    num_envs: 64
    vec_normalize:
      observation: false
      reward: false
    seed: 4
    output_dir: runs
    checkpoint_every_steps: 500000
    total_timesteps: 2000000
    eval:
      every_steps: 500000
      episodes: 1
      baselines:
      - passive
      - lqr
      - lqi
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 32
    name: ppo_std_kl_noise_hands_off_setup1_s4
