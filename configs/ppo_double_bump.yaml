# PPO on the thesis's double_bump scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/DoubleBump-v2}
eval: {scenarios: [double_bump], figure_scenario: double_bump}
