# SAC on the mixed distribution, driver out of the loop (the settings of sac_mixed_in_loop.yaml, which it takes).
# Measured with the frictionless steering of earlier versions (design fidelity, setup1, 8 envs, 2-core CPU alone: ~44 s for 40 k steps with 5 evaluations): best
# score 46.6 (seed 0, at 40 k) and 18.0 (seed 1, at 30 k) vs passive 63.8, LQR 8.2; the gust stays ~950 (passive
# 257) in every run; learning_rate 1e-4: 48.3 (seed 0).
base: sac_mixed_in_loop.yaml
env:
  kwargs: {driver: hands_off}
eval:
  # the benchmark's scenarios (the rack friction holds a hands-off wheel: bank and corner are within reach) and two more
  scenarios: [bump, double_bump, bank, corner, gust, rough_road]
  figure_scenario: bump
