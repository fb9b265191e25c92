# A quiet warm start of a robust FOPID tuning (auv-tuner tune --start-from), written by
# python -m auv_studies.quiet_starts (this project's; the training scenarios only): the grid
# point of each axis the runtime gain check accepts that keeps its fin off its limit in the
# training noise scenario, ranked by violated fin constraints there, then time at the limit,
# then the nominal error RMS; loaded after the graph's controller files and aids_water.yaml.
# depth: {'cascade_depth.kp': -0.1, 'cascade_depth.kd': -0.3, 'cascade_pitch.kp': -1.2, 'cascade_pitch.kd': -1.4, 'cascade_pitch.mu': 1.0, 'depth_filter_tau': 1.0, 'pitch_filter_tau': 0.1}; noise: 2 fin constraint(s) violated, at the limit 29.00 %; nominal error RMS 0.1077
# heading: {'heading.kp': 0.5, 'heading.kd': 2.0, 'heading.mu': 1.0, 'heading.integral.ki': 0.0, 'yaw_filter_tau': 0.5}; noise: 1 fin constraint(s) violated, at the limit 0.00 %; nominal error RMS 0.01974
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
    depth_filter_tau: 1.0
    pitch_filter_tau: 0.1
