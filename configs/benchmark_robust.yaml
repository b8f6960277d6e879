# The robustness benchmark: `aarb bench benchmark_robust`. PPO trained once for every plant (configs/ppo_robust_*.yaml:
# a fidelity mix of `full` and `nonlinear` cars with randomised vehicles) against PPO trained for one fidelity,
# each on every fidelity of the test split. About 35 minutes on 2 CPU cores (from its trainings' times: the
# nonlinear hands-off ones ~5 minutes each, the rest 1.5-4.5; it was run in three pieces, resumed).
seeds: 3
validation: {episodes: 12}
tune: []

# suite: the thesis's fixed scenarios and 8 held-out mixed episodes per driver mode, on the three fidelities,
# nominal cars (the stress protocol, `aarb eval --stress`, perturbs them).
suite:
  scenarios: [bump, double_bump, bank, corner]
  heldout: 8
  setups: [setup1]
  drivers: [hands_off, in_loop]
  fidelities: [design, full, nonlinear]
  seeds: 1
  env: {preview_s: 1.0, sensor_noise: 0.002}
  policies: [passive, lqr, lqi, hinf, preview_lqr, clairvoyant]

# agents: one label per training fidelity, and the robust one; the budgets of configs/benchmark.yaml.
agents:
  - {label: ppo_design, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000, setups: [setup1]}
  - {label: ppo_design, config: ppo_mixed_in_loop.yaml, total_timesteps: 1000000, setups: [setup1]}
  - {label: ppo_full, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000, setups: [setup1],
     set: {env.kwargs.fidelity: full}}
  - {label: ppo_full, config: ppo_mixed_in_loop.yaml, total_timesteps: 1000000, setups: [setup1],
     set: {env.kwargs.fidelity: full}}
  - {label: ppo_nonlinear, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000, setups: [setup1],
     set: {env.kwargs.fidelity: nonlinear}}
  - {label: ppo_nonlinear, config: ppo_mixed_in_loop.yaml, total_timesteps: 1000000, setups: [setup1],
     set: {env.kwargs.fidelity: nonlinear}}
  - {label: ppo_robust, config: ppo_robust_hands_off.yaml, total_timesteps: 2000000, setups: [setup1]}
  - {label: ppo_robust, config: ppo_robust_in_loop.yaml, total_timesteps: 1000000, setups: [setup1]}

workers: 2
output_dir: runs

quick:
  seeds: 2
  validation: {episodes: 4}
  tune: []
  suite: {scenarios: [bump], heldout: 2, setups: [setup1], drivers: [hands_off, in_loop], fidelities: [design, full],
          seeds: 1}
  setups: [setup1]
  set:
    ppo: {total_timesteps: 2048, num_envs: 8, algo.n_steps: 128, algo.batch_size: 256, algo.n_epochs: 2,
          eval.every_steps: 2048, eval.scenarios: [bump], checkpoint_every_steps: 2048}
