# The learned agents that use what only this benchmark has: imitation of the clairvoyant (DAgger) and residual
# RL on preview LQR, next to plain PPO with the same road preview and the classical controllers, on the bump
# cells of every fidelity. `aarb bench benchmark_learned` (about 25 minutes on 2 CPU cores). Not part of the
# default benchmark: its 15 minutes are spent already, and these trainings add about 20.
seeds: 2
validation: {episodes: 12}
tune: []

suite:
  scenarios: [bump, double_bump]
  heldout: 4
  setups: [setup1]
  drivers: [hands_off, in_loop]
  fidelities: [design, full, nonlinear]
  seeds: 3
  env: {preview_s: 1.0, sensor_noise: 0.002}
  policies: [passive, lqi, preview_lqr, clairvoyant]

# Hands off all three train on `full` (linear: the teacher is exact, the steps as fast as design); in the loop
# the residual trains on `nonlinear`, where its linear base is furthest from the floor, and the imitation on
# `full` (on nonlinear its teacher would be an iterative LQR of ~3 s per episode).
agents:
  - {label: ppo_preview, config: ppo_mixed_hands_off_preview.yaml, total_timesteps: 1000000,
     set: {env.kwargs.fidelity: full}}
  - {label: dagger, config: dagger_preview_hands_off.yaml, total_timesteps: 268800,
     set: {env.kwargs.fidelity: full}}
  - {label: dagger, config: dagger_preview_in_loop.yaml, total_timesteps: 268800,
     set: {env.kwargs.fidelity: full}}
  - {label: residual_ppo, config: residual_ppo_hands_off.yaml, total_timesteps: 300000,
     set: {env.kwargs.fidelity: full}}
  - {label: residual_ppo, config: residual_ppo_in_loop.yaml, total_timesteps: 200000,
     set: {env.kwargs.fidelity: nonlinear}}

workers: 2
output_dir: runs

quick:
  seeds: 1
  validation: {episodes: 2}
  suite: {scenarios: [bump], heldout: 0, drivers: [hands_off], fidelities: [design], seeds: 1}
  set:
    ppo: {total_timesteps: 1024, num_envs: 8, algo.n_steps: 64, algo.batch_size: 256, algo.n_epochs: 1,
          eval.every_steps: 1024, eval.scenarios: [bump], checkpoint_every_steps: 1024}
    dagger: {total_timesteps: 400, num_envs: 4, algo.rollout_steps: 50, algo.epochs: 2, eval.every_steps: 200,
             eval.scenarios: [bump]}
