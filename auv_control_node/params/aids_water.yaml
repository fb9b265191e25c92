# The structural aids of aids.yaml with the pitch feed-forward from the speed through the water
# (auv_control_node/aids.py), beyond the paper: load this file AFTER a type's working cascade set,
# INSTEAD of aids.yaml:
#   auv-controller depth --ros-args --params-file .../sifoflc_cascade.yaml --params-file .../aids_water.yaml
# * feedforward_speed: the speed through the water the vehicle is commanded to, the cruise speed
#   of the 1500 rpm propeller sqrt(X_prop / -X_u|u|) = sqrt(3.86 / 1.62) = 1.5436 m/s (Prestero
#   2001, Table 8.1; auv_sim_node.plant.cruise_speed). aids.yaml takes the odometry's u, which is
#   over ground: a 0.3 m/s current moved the aided SIFOFLC's depth RMS from 1.9e-6 m to 8.3e-3 m;
#   from this speed a uniform current changes nothing the controllers see;
# * everything else as aids.yaml (feed-forward on, yaw_rate_ff_gain 0.539 rad/(rad/s), ordinary
#   integral paths with ki = +0.05 on the heading stage and -0.05 on the cascade's depth stage).
/**:
  ros__parameters:
    feedforward: true
    feedforward_speed: 1.5436
    yaw_rate_ff_gain: 0.539
    heading:
      integral:
        ki: 0.05
    cascade_depth:
      integral:
        ki: -0.05
