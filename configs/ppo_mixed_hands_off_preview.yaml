# PPO that sees 1 s of road ahead (the rival of preview_lqr), driver out of the loop.
# Design fidelity here; aarb bench trains it on `full`. Budget, learning rate and the rest: ppo_mixed_hands_off.yaml.
base: ppo_mixed_hands_off.yaml
env:
  kwargs: {preview_s: 1.0}
policy:
  observation: [roll, v_y, yaw_rate, yaw_rate_ref, yaw_rate_error_integral, lateral_deviation, heading,
                steering_wheel_angle, steering_wheel_torque, previous_action, preview]
eval:
  baselines: [passive, lqr, lqi, preview_lqr]
