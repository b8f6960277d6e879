# PPO hands off, trained once for every plant: a quarter of the cars on the nonlinear fidelity and the rest on
# `full`, every car's vehicle and driver drawn per episode around the nominal one (the stress protocol's joint
# ranges: mass +-20 %, 60-140 km/h, K&C gradients and tyre stiffness +-30/20 %, steering friction 1-3 N m;
# the actuator's bandwidth 5-20 Hz, which acts on the nonlinear cars). Checkpoints are selected on the
# validation split driven on `nonlinear` (env.kwargs.fidelity), the hardest plant.
base: ppo_mixed_hands_off.yaml
env:
  kwargs:
    fidelity: nonlinear
    randomize:
      mass_scale: [0.8, 1.2]
      speed_kmh: [60.0, 140.0]
      bump_steer_scale: [0.7, 1.3]
      bump_camber_scale: [0.7, 1.3]
      cornering_stiffness_scale: [0.8, 1.2]
      steering_friction_nm: [1.0, 3.0]
      actuator_bandwidth_hz: [5.0, 20.0]
  fidelity_mix: {full: 0.75, nonlinear: 0.25}
total_timesteps: 2000000
