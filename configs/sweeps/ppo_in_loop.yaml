# PPO's hyperparameters for ppo_mixed_in_loop (lane-keeping driver in the loop): aarb sweep ppo_mixed_in_loop --space ppo_in_loop --trials 12
# Trial 0 is the config's own values (the shipped tuning), so the sweep's best is measured against it on the
# same budget and validation split. The ranges bracket the config's values; 500 k steps is a third of its budget.
params:
  algo.learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}
  algo.n_epochs: {type: int, low: 3, high: 10}
  algo.gae_lambda: {type: float, low: 0.9, high: 0.99}
  algo.clip_range: {type: float, low: 0.1, high: 0.3}
  algo.batch_size: {type: categorical, choices: [2048, 4096, 8192]}
  policy.log_std_init: {type: float, low: -4.0, high: -1.5}
  policy.net_arch: {type: categorical, choices: [[64, 64], [128, 128]]}
seeds: 2
total_timesteps: 500000
eval_every_steps: 100000
sampler: {name: tpe, seed: 0, n_startup_trials: 4}
pruner: {name: median, n_startup_trials: 3}
enqueue_config: true
