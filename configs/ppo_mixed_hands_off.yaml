# PPO on the mixed distribution, driver out of the loop.
# Design fidelity here; an agent trained on design does not transfer to `full`/`nonlinear` (bump cost 727x
# the floor on full). `--set env.kwargs.fidelity=full` (as aarb bench does) trains on the full linear model at
# the same speed: with the frictionless steering of earlier versions best score 3.4 (seed 0) and 21.7 (seed 1) at 3 M steps, vs passive 34 on full.
base: base_ppo.yaml
env:
  id: AARB/Mixed-v2
  # normalize_floor: passive cost + 0.001 per second as the normaliser (see aarb_env/episode/fleet.py)
  kwargs: {driver: hands_off, normalize_floor: 0.001}
algo:
  learning_rate: 1.0e-3     # hands-off signals are small (cm, 0.01 deg/s): 3e-4 grows the gains too slowly (51 vs 43 at 2 M steps); 2e-3 is unstable
policy:
  # bias-free (odd) actor: a learned steady torque drifts a hands-off car out of its lane on straight roads
  actor_bias: false
  # slow signals only (no heave/pitch, no rates: a gain on them chatters); the env keeps every state
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action]
checkpoint_every_steps: 500000
total_timesteps: 3000000   # about 100 s here; still improving (seed 0: 44.9 at 4 M with lr 3e-4; seed 1: 39.3 at 3 M with lr 1e-3)
eval:
  every_steps: 500000
  # the benchmark's scenarios (the rack friction holds a hands-off wheel: bank and corner are within reach) and two more
  scenarios: [bump, double_bump, bank, corner, gust, rough_road]
  figure_scenario: bump
