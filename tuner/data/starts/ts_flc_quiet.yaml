# A quiet warm start of a robust T-S FLC tuning (auv-tuner tune --start-from), written by
# python -m auv_studies.quiet_starts (this project's; the training scenarios only): the grid
# point of each axis the runtime gain check accepts that keeps its fin off its limit in the
# training noise scenario, ranked by violated fin constraints there, then time at the limit,
# then the nominal error RMS; loaded after the graph's controller files and aids_water.yaml.
# depth: {'cascade_depth.r': -0.1, 'cascade_pitch.r': -0.7, 'depth_filter_tau': 1.0, 'pitch_filter_tau': 0.05}; noise: 2 fin constraint(s) violated, at the limit 11.92 %; nominal error RMS 0.1015
# heading: {'heading.r': 2.0, 'heading.integral.ki': 0.02, 'yaw_filter_tau': 0.2}; noise: 2 fin constraint(s) violated, at the limit 11.12 %; nominal error RMS 0.007421
/**:
  ros__parameters:
    feedforward: true
    feedforward_speed: 1.5436
    yaw_rate_ff_gain: 0.539
    heading:
      integral:
        ki: 0.02
      ts_flc:
        r: 2.0
    cascade_depth:
      integral:
        ki: -0.05
      ts_flc:
        r: -0.1
    controller_type: ts_flc
    structure: cascade
    yaw_filter_tau: 0.2
    cascade_pitch:
      ts_flc:
        r: -0.7
    depth_filter_tau: 1.0
    pitch_filter_tau: 0.05
