# Residual SAC on preview LQR, driver out of the loop (agents/training/residual.py); SAC's settings are
# sac_mixed_hands_off.yaml's. The actor's mean starts at zero: the first policy is preview LQR.
base: sac_mixed_hands_off.yaml
env:
  kwargs: {preview_s: 1.0}
policy:
  residual: preview_lqr
  preview_encoder: {kind: basis, size: 4}
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action, preview]
eval:
  baselines: [passive, lqr, lqi, preview_lqr]
