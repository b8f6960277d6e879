# PPO on the thesis's corner scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/Corner-v2}
eval: {scenarios: [corner], figure_scenario: corner}
