# PPO on the mixed distribution, lane-keeping driver in the loop.
# Design fidelity here; trained on design it is 4-7x the floor on nonlinear bumps. `--set
# env.kwargs.fidelity=nonlinear` (as aarb bench does; ~8 k env-steps/s): with the frictionless steering of
# earlier versions best score 1.28 at 0.75 M steps, and
# it transfers to design and full (1.3-1.5 on the bumps, LQI 1.9-4.0).
base: base_ppo.yaml
env:
  id: AARB/Mixed-v2
  # normalize_floor: the normaliser is the passive cost + 0.001 per second (a constant 10 % torque's cost),
  # so that a small bump's cost is not amplified thousands of times (see aarb_env/episode/fleet.py)
  kwargs: {normalize_floor: 0.001}
policy:
  log_std_init: -3.0
  # the network sees the slow signals only: no heave/pitch (the bar cannot move them) and no roll rate
  # (a gain on it pays the torque-rate price on every bump); the env still observes every state (baselines)
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action]
total_timesteps: 1500000   # about 90 s on a 2-core CPU
eval:
  every_steps: 250000
  scenarios: [bump, double_bump, bank, corner]
  figure_scenario: bank
