# PPO on the thesis's bump scenario alone (hands off).
base: base_ppo.yaml
env:
  id: AARB/Bump-v2
  kwargs: {driver: hands_off}
eval: {scenarios: [bump], figure_scenario: bump}
