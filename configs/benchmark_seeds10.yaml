# The headline's benchmark with ten training seeds: `aarb bench benchmark_seeds10`. configs/benchmark.yaml with
# `seeds: 10` (everything else the same): the learned agents' intervals, which resample their training seeds, are
# then no longer read off three. Wall time not yet measured; estimated from the default's (training ~10 min for 3
# seeds, evaluation ~4.5 min, mostly the classical floors): about 45 minutes on 2 CPU cores.
#
# The evaluation protocol: every agent trains with `seeds` training seeds (all of them reported, never the
# best); its checkpoint is chosen on the frozen `validation` split of mixed episodes; the classical baselines
# of `tune` also play tuned (their knob chosen on the same validation split); the test is the suite: the
# thesis's fixed scenarios plus `heldout` frozen mixed episodes that no training or selection saw.
seeds: 10
validation: {episodes: 12}
tune: [lqr, lqi, hinf, preview_lqr]

# suite: where every policy is evaluated (aarb eval --suite configs/benchmark.yaml uses this section).
# The thesis's fixed scenarios are deterministic; the seeds vary the sensor noise: white, 0.2 % of each
# signal's nominal scale (0.002 deg/s of yaw rate, 1 mm of lateral deviation: a good sensor). The
# high-gain hands-off LQR is sensitive to it (with the frictionless steering of earlier versions its bump cost
# doubled from 0 to 0.2 % and grew 150-fold at 2 %).
suite:
  scenarios: [bump, double_bump, bank, corner]
  heldout: 8
  setups: [setup1, setup2]
  drivers: [hands_off, in_loop]
  fidelities: [design, nonlinear]
  seeds: 3
  env: {preview_s: 1.0, sensor_noise: 0.002}
  policies: [passive, lqr, lqi, hinf, preview_lqr, clairvoyant]

# agents: trained on the mixed distribution, one run per driver mode, setup and training seed; config paths
# are relative to this file. Setup 1 only (setup 2 flips the sign of the bar's yaw authority; add it to
# `setups` for twice the training time): with three seeds per agent the benchmark takes ~15 minutes
# (training 10, evaluation 4.5, mostly the nonlinear clairvoyant floors).
# Training fidelity: agents trained on the design model did not transfer (hands-off PPO: bump cost 727x the
# floor on `full`, 3580x on `nonlinear`, where LQI stayed at 28x), so PPO trains hands off on `full` (linear,
# as fast as design) and in the loop on `nonlinear` (4x slower per step). SAC stays on design: on `nonlinear`
# it diverged within 10-20 k.
agents:
  - {label: ppo, config: ppo_mixed_hands_off.yaml, total_timesteps: 2000000, setups: [setup1],
     set: {env.kwargs.fidelity: full}}
  - {label: ppo, config: ppo_mixed_in_loop.yaml, total_timesteps: 1000000, setups: [setup1],
     set: {env.kwargs.fidelity: nonlinear}}
  - {label: sac, config: sac_mixed_hands_off.yaml, total_timesteps: 40000, setups: [setup1]}
  - {label: sac, config: sac_mixed_in_loop.yaml, total_timesteps: 40000, setups: [setup1]}
  - {label: ppo_preview, config: ppo_mixed_hands_off_preview.yaml, total_timesteps: 2000000, setups: [setup1],
     set: {env.kwargs.fidelity: full}}

workers: 2
output_dir: runs

# aarb bench --quick: the same pipeline in a few minutes (a smoke test, not a result).
quick:
  seeds: 2
  validation: {episodes: 4}
  tune: [lqr]
  suite: {scenarios: [bump, bank], heldout: 2, setups: [setup1], drivers: [hands_off, in_loop], fidelities: [design],
          seeds: 2}
  setups: [setup1]
  set:
    ppo: {total_timesteps: 2048, num_envs: 8, algo.n_steps: 128, algo.batch_size: 256, algo.n_epochs: 2,
          eval.every_steps: 2048, eval.scenarios: [bump], checkpoint_every_steps: 2048}
    sac: {total_timesteps: 512, num_envs: 4, algo.learning_starts: 256, algo.batch_size: 64,
          eval.every_steps: 512, eval.scenarios: [bump], checkpoint_every_steps: 512}
