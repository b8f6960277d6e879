# The hands-off ablation of the learners: `aarb bench benchmark_ablation` (about 37 minutes on 2 CPU cores: the
# published runs took 1631 s for the first seven rows and 548 s for the two `_noise` rows).
#
# Each PPO agent below is the shipped hands-off PPO (ppo_mixed_hands_off.yaml, trained on `full`) with one change
# more than the row before it, and the residual PPO on preview LQR as shipped in 0.2 and with the same changes; five
# training seeds each, so that the report's headline, its probabilities of improvement and its training-stability
# table say what each change buys, with intervals. The suite is the hands-off half of the default benchmark on the
# linear fidelities (design and full: the agents train on full), with tuned LQR and preview LQR as the classical
# references.
seeds: 5
validation: {episodes: 32}
tune: [lqr, preview_lqr]

suite:
  scenarios: [bump, double_bump, bank, corner]
  heldout: 12
  setups: [setup1]
  drivers: [hands_off]
  fidelities: [design, full]
  seeds: 3
  env: {preview_s: 1.0, sensor_noise: 0.002}
  policies: [passive, lqr, lqi, preview_lqr, clairvoyant]

# The rows, in order (each a label of the report's tables):
#   ppo_0.2     the hands-off PPO of aarb-gym 0.2: exploration std 0.135 of the action (270 N m), no KL limit
#   ppo_std     exploration std 0.030 (60 N m; log_std_init -3.5): the torque the task needs is 2-7 % of the range
#   ppo_std_kl  and PPO's updates stopped at a KL of 0.03 (target_kl 0.02)
#   ppo_std_kl_lin  and the learning rate falling linearly to 0 (lin_1e-3)
#   ppo_std45_kl_lin  the same with exploration std 0.011 (22 N m; log_std_init -4.5)
#   residual_0.2      residual PPO on preview LQR as in aarb-gym 0.2 (std 0.135, learning rate 3e-4)
#   residual_std_kl_lin  the same with std 0.030, target_kl 0.02 and lin_3e-4
#   residual_std_kl_lin_noise  and trained with the suite's sensor noise (0.2 % of each signal's scale)
#   ppo_std_kl_noise  ppo_std_kl trained with the suite's sensor noise
agents:
  - {label: ppo_0.2, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, policy.log_std_init: -2.0, algo.target_kl: null, algo.learning_rate: 1.0e-3}}
  - {label: ppo_std, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, policy.log_std_init: -3.5, algo.target_kl: null, algo.learning_rate: 1.0e-3}}
  - {label: ppo_std_kl, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, policy.log_std_init: -3.5, algo.target_kl: 0.02, algo.learning_rate: 1.0e-3}}
  - {label: ppo_std_kl_lin, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, policy.log_std_init: -3.5, algo.target_kl: 0.02, algo.learning_rate: lin_1e-3}}
  - {label: ppo_std45_kl_lin, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, policy.log_std_init: -4.5, algo.target_kl: 0.02, algo.learning_rate: lin_1e-3}}
  - {label: residual_0.2, config: residual_ppo_hands_off.yaml, total_timesteps: 1000000,
     set: {env.kwargs.fidelity: full, env.kwargs.sensor_noise: 0.0, eval.every_steps: 250000,
           policy.log_std_init: -2.0, algo.target_kl: null, algo.learning_rate: 3.0e-4}}
  - {label: residual_std_kl_lin, config: residual_ppo_hands_off.yaml, total_timesteps: 1000000,
     set: {env.kwargs.fidelity: full, env.kwargs.sensor_noise: 0.0, eval.every_steps: 250000,
           policy.log_std_init: -3.5, algo.target_kl: 0.02, algo.learning_rate: lin_3e-4}}
  - {label: residual_std_kl_lin_noise, config: residual_ppo_hands_off.yaml, total_timesteps: 1000000,
     set: {env.kwargs.fidelity: full, env.kwargs.sensor_noise: 0.002, eval.every_steps: 250000,
           policy.log_std_init: -3.5, algo.target_kl: 0.02, algo.learning_rate: lin_3e-4}}
  - {label: ppo_std_kl_noise, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000,
     set: {env.kwargs.fidelity: full, env.kwargs.sensor_noise: 0.002, policy.log_std_init: -3.5,
           algo.target_kl: 0.02, algo.learning_rate: 1.0e-3}}

workers: 2
output_dir: runs

# aarb bench benchmark_ablation --quick: the same pipeline in a few minutes (a smoke test, not a result).
quick:
  seeds: 1
  validation: {episodes: 4}
  suite: {scenarios: [bump], heldout: 2, fidelities: [design], seeds: 1}
  set:
    ppo: {total_timesteps: 2048, num_envs: 8, algo.n_steps: 128, algo.batch_size: 256, algo.n_epochs: 2,
          eval.every_steps: 2048, eval.scenarios: [bump], checkpoint_every_steps: 2048}
