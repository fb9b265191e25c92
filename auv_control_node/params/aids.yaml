# Structural aids, beyond the paper (auv_control_node/aids.py): load this file AFTER a type's
# working cascade set (later files win), for any controller type:
#   auv-controller depth --ros-args --params-file .../sifoflc_cascade.yaml --params-file .../aids.yaml
# * feedforward: the cascade's pitch command gets -asin(z_dot_ref / u) (the pitch the depth ramp
#   needs at the measured speed) and the rudder yaw_rate_ff_gain * r_ref;
#   yaw_rate_ff_gain = 0.539 rad/(rad/s) is the rudder of the mission's steady spiral per unit yaw
#   rate on the nonlinear model (auv_studies.feedforward.yaw_rate_ff_gain(4 pi / 300, 0.1));
# * integral paths: ordinary integrals (lambda = 1, exact integrator, clamp anti-windup) on the
#   heading stage and the cascade's depth stage, with the sign of each stage's law (heading r > 0,
#   depth stages r < 0). The gains are a hand-set starting point, not tuned.
/**:
  ros__parameters:
    feedforward: true
    yaw_rate_ff_gain: 0.539
    heading:
      integral:
        ki: 0.05
    cascade_depth:
      integral:
        ki: -0.05
