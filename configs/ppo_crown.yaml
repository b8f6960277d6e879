# PPO on the thesis's crown scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/Crown-v2}
eval: {scenarios: [crown], figure_scenario: crown}
