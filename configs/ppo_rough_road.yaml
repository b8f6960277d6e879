# PPO on the thesis's rough_road scenario alone (in loop).
base: base_ppo.yaml
env: {id: AARB/RoughRoad-v2}
eval: {scenarios: [rough_road], figure_scenario: rough_road}
