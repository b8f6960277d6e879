# PPO on the thesis's bank scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/Bank-v2}
eval: {scenarios: [bank], figure_scenario: bank}
