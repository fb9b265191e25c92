# A quiet warm start of a robust SIFOFLC tuning (auv-tuner tune --start-from), written by
# python -m auv_studies.quiet_starts (this project's; the training scenarios only): the grid
# point of each axis the runtime gain check accepts that keeps its fin off its limit in the
# training noise scenario, ranked by violated fin constraints there, then time at the limit,
# then the nominal error RMS; loaded after the graph's controller files and aids_water.yaml.
# depth: {'cascade_depth.r': -0.1, 'cascade_depth.alpha': 0.3, 'cascade_pitch.r': -2.4, 'cascade_pitch.alpha': 0.7, 'depth_filter_tau': 1.0, 'pitch_filter_tau': 0.05}; noise: 1 fin constraint(s) violated, at the limit 0.00 %; nominal error RMS 0.09954
# heading: {'heading.r': 4.0, 'heading.alpha': 0.8, 'heading.integral.ki': 0.0, 'yaw_filter_tau': 0.2}; noise: 2 fin constraint(s) violated, at the limit 8.20 %; nominal error RMS 0.007358
/**:
  ros__parameters:
    feedforward: true
    feedforward_speed: 1.5436
    yaw_rate_ff_gain: 0.539
    heading:
      integral:
        ki: 0.0
      sifoflc:
        r: 4.0
        alpha: 0.8
    cascade_depth:
      integral:
        ki: -0.05
      sifoflc:
        r: -0.1
        alpha: 0.3
    controller_type: sifoflc
    structure: cascade
    yaw_filter_tau: 0.2
    cascade_pitch:
      sifoflc:
        r: -2.4
        alpha: 0.7
    depth_filter_tau: 1.0
    pitch_filter_tau: 0.05
