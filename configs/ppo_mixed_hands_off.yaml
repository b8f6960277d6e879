# PPO on the mixed distribution, driver out of the loop (aarb bench trains it on `full`: an agent trained on the
# design model does not transfer to `full`/`nonlinear`, bump cost 727x the floor on full).
#
# What makes it learn (configs/benchmark_ablation.yaml; docs/agents/training.md#what-makes-hands-off-ppo-learn):
# exploration at the scale of the task and PPO's updates stopped at a KL limit (five seeds: test IQM 0.89 and every
# seed within 0.06 of its best validation score to the end, against 0.52 and none for 0.2's settings).
base: base_ppo.yaml
env:
  id: AARB/Mixed-v2
  # normalize_floor: passive cost + 0.001 per second as the normaliser (see aarb_env/episode/fleet.py)
  kwargs: {driver: hands_off, normalize_floor: 0.001}
algo:
  # hands-off signals are small (cm, 0.01 deg/s): 3e-4 grows the gains too slowly; falling linearly to 0
  # (lin_1e-3) left three seeds of five at their start (benchmark_ablation's ppo_std_kl_lin)
  learning_rate: 1.0e-3
  # an update stops once its KL from the rollout's policy passes 1.5 x 0.02: with a small exploration std a
  # large step of the mean is a large KL, and without the stop one update can move the gains past the lane's
  # stability (the validation IQM of 0.2's PPO fell from 0.6 to -13 within 0.5 M steps)
  target_kl: 0.02
policy:
  # bias-free (odd) actor: a learned steady torque drifts a hands-off car out of its lane on straight roads
  actor_bias: false
  # exploration std 0.030 of the +-2000 N m range (60 N m at unit features; gSDE, so it shrinks with the state): the
  # optimal hands-off torque stays within 2-7 % of the range (the clairvoyant's bump peak is 76 N m); 0.2's -2.0
  # (270 N m) priced every small episode's exploration at many times its passive cost
  log_std_init: -3.5
  # slow signals only (no heave/pitch, no rates: a gain on them chatters); the env keeps every state
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action]
checkpoint_every_steps: 500000
total_timesteps: 2000000   # about 85 s on one core
eval:
  every_steps: 500000
  # the benchmark's scenarios (the rack friction holds a hands-off wheel: bank and corner are within reach) and two more
  scenarios: [bump, double_bump, bank, corner, gust, rough_road]
  figure_scenario: bump
