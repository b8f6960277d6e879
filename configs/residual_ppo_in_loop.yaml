# Residual PPO on preview LQR, lane-keeping driver in the loop, 1 s of road ahead (agents/training/residual.py). The
# PPO settings are ppo_mixed_in_loop.yaml's; aarb bench trains it on `nonlinear`, where the linear base is
# furthest from the floor.
base: ppo_mixed_in_loop.yaml
env:
  kwargs: {preview_s: 1.0}
algo:
  learning_rate: 3.0e-4
policy:
  residual: preview_lqr
  preview_encoder: {kind: basis, size: 4}
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action, preview]
total_timesteps: 1000000
eval:
  every_steps: 100000
  baselines: [passive, lqr, lqi, preview_lqr]
