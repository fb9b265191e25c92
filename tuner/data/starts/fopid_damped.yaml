# A damped warm start of a robust FOPID tuning (auv-tuner tune --start-from), this
# project's rule over fopid_quiet.yaml: the error filters at 0.5 s (yaw, depth) and 0.2 s
# (pitch), and on each axis the largest gyro rate damping of 2, 1, 0.5 rad/(rad/s) that
# the runtime gain check accepts (auv_control_node.safety; here yaw_rate_damping
# 2, pitch_rate_damping 0.5); loaded after the graph's controller files and
# aids_water.yaml.
/**:
  ros__parameters:
    feedforward: true
    feedforward_speed: 1.5436
    yaw_rate_ff_gain: 0.539
    heading:
      integral:
        ki: 0.0
      fopid:
        kp: 0.5
        ki: 0.0
        kd: 2.0
        mu: 1.0
    cascade_depth:
      integral:
        ki: -0.05
      fopid:
        kp: -0.1
        kd: -0.3
    controller_type: fopid
    structure: cascade
    yaw_filter_tau: 0.5
    cascade_pitch:
      fopid:
        kp: -1.2
        kd: -1.4
        mu: 1.0
    depth_filter_tau: 0.5
    pitch_filter_tau: 0.2
    yaw_rate_damping: 2.0
    pitch_rate_damping: 0.5
