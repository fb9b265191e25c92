# Search ranges of the structural aids (auv_control_node/aids.py) when a tuning searches them
# (auv-tuner tune --aids; tuner.search.space.build_space(..., aids=True)), this project's, not the
# paper's. The feed-forward itself is switched on for both controllers with the speed through the
# water (feedforward: true, feedforward_speed 1.5436 m/s, as params/aids_water.yaml); the search
# tunes the gains: the integral paths' ki and the rudder per unit of reference yaw rate.
source: >-
  This project (not the paper). Ranges around the hand-set aids.yaml values with the signs of
  auv_control_node.tracking: heading integral ki = +0.05 rad/(rad s) and cascade depth integral
  ki = -0.05 rad/(m s) (each range reaches 10x that), and the steady-spiral rudder gain
  0.539 rad/(rad s) of auv_studies.feedforward.yaw_rate_ff_gain (the range reaches about 2x it
  and 0, no feed-forward).
note: >-
  Stage sections hold {integral: {field: [lo, hi]}} (the IntegralConfig of that stage);
  run: holds AxisConfig fields of the heading controller node. lam stays 1 (an ordinary
  integral), the integrator exact and the anti-windup clamp.
heading:
  integral:
    ki: [0.0, 0.5]
cascade_depth:
  integral:
    ki: [-0.5, 0.0]
run:
  yaw_rate_ff_gain: [0.0, 1.2]
