# PPO hands off on what a production chassis controller measures (sensors: production, aarb_env/episode/sensors.py), on
# the `full` linear model. Its full-state counterpart: ppo_mixed_hands_off with env.kwargs.fidelity=full.
base: ppo_mixed_hands_off.yaml
env:
  kwargs: {fidelity: full, sensors: production}
policy:
  observation: null   # every sensor
total_timesteps: 2000000
