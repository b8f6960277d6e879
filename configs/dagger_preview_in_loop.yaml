# Imitation of the clairvoyant optimum (DAgger, agents/training/imitation.py), lane-keeping driver in the loop, seeing
# 1 s of road ahead; the settings of dagger_preview_hands_off.yaml. On `nonlinear` the teacher is the iterative
# LQR from the full linear twin's law (locally optimal, ~3 s per episode): allowed, and the run's log and
# summary say so.
base: dagger_preview_hands_off.yaml
name: dagger_preview_in_loop
env:
  kwargs: {driver: in_loop}
policy:
  actor_bias: true        # in the loop the driver holds the lane; the bias is harmless
