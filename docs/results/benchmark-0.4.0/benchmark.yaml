source: configs/benchmark.yaml
quick: false
suite:
  scenarios:
  - bump
  - double_bump
  - bank
  - corner
  setups:
  - setup1
  - setup2
  drivers:
  - hands_off
  - in_loop
  fidelities:
  - design
  - nonlinear
  seeds:
  - 0
  - 1
  - 2
  policies:
  - passive
  - lqr
  - lqi
  - hinf
  - preview_lqr
  - clairvoyant
  env:
    preview_s: 1.0
    sensor_noise: 0.002
  heldout: 8
  vehicles:
  - large_suv
workers: 2
seeds:
- 0
- 1
- 2
tune:
- lqr
- lqi
- hinf
- preview_lqr
validation:
  episodes: 12
  seed: null
trainings:
- label: ppo
  name: ppo_hands_off_setup1_s0
  seed: 0
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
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
      validation_episodes: 12
    name: ppo_hands_off_setup1_s0
- label: ppo
  name: ppo_hands_off_setup1_s1
  seed: 1
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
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
      validation_episodes: 12
    name: ppo_hands_off_setup1_s1
- label: ppo
  name: ppo_hands_off_setup1_s2
  seed: 2
  source: configs/ppo_mixed_hands_off.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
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
      validation_episodes: 12
    name: ppo_hands_off_setup1_s2
- label: ppo
  name: ppo_in_loop_setup1_s0
  seed: 0
  source: configs/ppo_mixed_in_loop.yaml
  config:
    env:
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: nonlinear
        normalize_floor: 0.001
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.0003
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
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.0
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
    checkpoint_every_steps: 200000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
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
      figure_scenario: bank
      validation_episodes: 12
    name: ppo_in_loop_setup1_s0
- label: ppo
  name: ppo_in_loop_setup1_s1
  seed: 1
  source: configs/ppo_mixed_in_loop.yaml
  config:
    env:
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: nonlinear
        normalize_floor: 0.001
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.0003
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
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.0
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
    checkpoint_every_steps: 200000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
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
      figure_scenario: bank
      validation_episodes: 12
    name: ppo_in_loop_setup1_s1
- label: ppo
  name: ppo_in_loop_setup1_s2
  seed: 2
  source: configs/ppo_mixed_in_loop.yaml
  config:
    env:
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: nonlinear
        normalize_floor: 0.001
      id: AARB/Mixed-v2
    algo:
      name: ppo
      learning_rate: 0.0003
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
    policy:
      net_arch:
      - 64
      - 64
      activation: tanh
      log_std_init: -3.0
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
    checkpoint_every_steps: 200000
    total_timesteps: 1000000
    eval:
      every_steps: 250000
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
      figure_scenario: bank
      validation_episodes: 12
    name: ppo_in_loop_setup1_s2
- label: sac
  name: sac_hands_off_setup1_s0
  seed: 0
  source: configs/sac_mixed_hands_off.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 0
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bump
      validation_episodes: 12
    name: sac_hands_off_setup1_s0
- label: sac
  name: sac_hands_off_setup1_s1
  seed: 1
  source: configs/sac_mixed_hands_off.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 1
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bump
      validation_episodes: 12
    name: sac_hands_off_setup1_s1
- label: sac
  name: sac_hands_off_setup1_s2
  seed: 2
  source: configs/sac_mixed_hands_off.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 2
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bump
      validation_episodes: 12
    name: sac_hands_off_setup1_s2
- label: sac
  name: sac_in_loop_setup1_s0
  seed: 0
  source: configs/sac_mixed_in_loop.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 0
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bank
      validation_episodes: 12
    name: sac_in_loop_setup1_s0
- label: sac
  name: sac_in_loop_setup1_s1
  seed: 1
  source: configs/sac_mixed_in_loop.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 1
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bank
      validation_episodes: 12
    name: sac_in_loop_setup1_s1
- label: sac
  name: sac_in_loop_setup1_s2
  seed: 2
  source: configs/sac_mixed_in_loop.yaml
  config:
    env:
      id: AARB/Mixed-v2
      kwargs:
        driver: in_loop
        setup: setup1
        fidelity: design
        normalize_floor: 0.001
    algo:
      name: sac
      learning_rate: 3.0e-05
      buffer_size: 1000000
      learning_starts: 0
      batch_size: 512
      tau: 0.005
      gamma: 0.99
      train_freq: 16
      gradient_steps: 16
      use_sde: true
      sde_sample_freq: -1
      ent_coef: 0.001
    policy:
      net_arch:
      - 64
      - 64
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
    num_envs: 8
    vec_normalize:
      observation: false
      reward: true
    seed: 2
    output_dir: runs
    checkpoint_every_steps: 200000
    total_timesteps: 40000
    eval:
      every_steps: 10000
      episodes: 1
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      baselines:
      - passive
      - lqr
      - lqi
      figure_scenario: bank
      validation_episodes: 12
    name: sac_in_loop_setup1_s2
- label: ppo_preview
  name: ppo_preview_hands_off_setup1_s0
  seed: 0
  source: configs/ppo_mixed_hands_off_preview.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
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
      - preview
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
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 12
    name: ppo_preview_hands_off_setup1_s0
- label: ppo_preview
  name: ppo_preview_hands_off_setup1_s1
  seed: 1
  source: configs/ppo_mixed_hands_off_preview.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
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
      - preview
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
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 12
    name: ppo_preview_hands_off_setup1_s1
- label: ppo_preview
  name: ppo_preview_hands_off_setup1_s2
  seed: 2
  source: configs/ppo_mixed_hands_off_preview.yaml
  config:
    env:
      kwargs:
        driver: hands_off
        setup: setup1
        fidelity: full
        normalize_floor: 0.001
        preview_s: 1.0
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
      - preview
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
      - preview_lqr
      scenarios:
      - bump
      - double_bump
      - bank
      - corner
      - gust
      - rough_road
      figure_scenario: bump
      validation_episodes: 12
    name: ppo_preview_hands_off_setup1_s2
