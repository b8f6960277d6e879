# PPO on the thesis's gust scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/Gust-v2}
eval: {scenarios: [gust], figure_scenario: gust}
