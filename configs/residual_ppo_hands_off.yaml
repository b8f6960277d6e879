# Residual PPO on preview LQR, driver out of the loop: the torque is preview LQR's plus the network's
# (agents/training/residual.py), the network's output starts at zero, so the first policy is preview LQR itself.
# The PPO settings are ppo_mixed_hands_off_preview.yaml's; aarb bench trains it on `full`.
base: ppo_mixed_hands_off_preview.yaml
env:
  # the benchmark suite's sensor noise (0.2 % of each signal's scale): trained without it, the residual is worse than
  # its base on the noisy test (P = 0.20), trained with it better (P = 0.76; benchmark_ablation's _noise row)
  kwargs: {sensor_noise: 0.002}
algo:
  # a residual is a correction: small steps, falling to 0, keep the base's score while it learns (with the parent's
  # exploration std 0.030 and KL stop; 0.2's std 0.135 and constant 3e-4 drifted below the base in every seed)
  learning_rate: lin_3e-4
policy:
  residual: preview_lqr
  preview_encoder: {kind: basis, size: 4}
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action, preview]
total_timesteps: 1000000
eval:
  every_steps: 250000
