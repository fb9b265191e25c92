# Robust T-S FLC set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 4, 5, 10 x 20: the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety), first among those whose training ballast run is within
# max(2x, 1 mm) of their training nominal depth RMS; objective tracking with the
# fin constraints over the 8 training scenarios (tuner/data/scenarios/training.yaml),
# their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water), tuner/data/robust_ranges.yaml, the error filters
# (tuner/data/filter_ranges.yaml) and the gyro rate damping
# (tuner/data/damping_ranges.yaml); the gain check on, warm-started from
# tuner/data/starts/ts_flc_unfiltered.yaml, _quiet.yaml and _damped.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 16.29608446159234
# nominal tracking score: 1.5207019844826104
# HPSO-tuned ts_flc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 16.2961, seed 1, results ts_flc_robust_seed1.jsonl.
# Holds the tuned fields only; the tuning took the others from the graph's controller
# files. Load it with --params-file on both controllers, after those files.
/**:
  ros__parameters:
    controller_type: ts_flc
    structure: cascade
    feedforward: true
    feedforward_speed: 1.5436
    heading:
      ts_flc:
        r: 0.6876800361140649
      integral:
        ki: 0.027458593373824773
    cascade_depth:
      ts_flc:
        r: -0.2699366705757393
      integral:
        ki: -0.06055121511578882
    cascade_pitch:
      ts_flc:
        r: -0.9240453095609115
    yaw_rate_ff_gain: 0.48509242520129436
    yaw_filter_tau: 1.8719805774530118
    depth_filter_tau: 0.9107188918619356
    pitch_filter_tau: 0.3541941930752125
    yaw_rate_damping: 2.318337795231073
    pitch_rate_damping: 0.05714286442921963
