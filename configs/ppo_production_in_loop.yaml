# PPO with the driver in the loop on what a production chassis controller measures (sensors: production: IMU,
# steering angle and torque, ride heights, wheel speeds, the bar's torque, the lane camera's yaw-rate request;
# each with bias, noise, quantisation and latency, aarb_env/episode/sensors.py), on the `full` linear model. Its
# full-state counterpart: ppo_mixed_in_loop with env.kwargs.fidelity=full.
base: ppo_mixed_in_loop.yaml
env:
  kwargs: {fidelity: full, sensors: production}
policy:
  observation: null   # every sensor (the full-state configs pick slow states the sensors do not give)
total_timesteps: 1000000
