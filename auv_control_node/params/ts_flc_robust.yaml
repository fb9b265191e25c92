# Robust T-S FLC set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 20 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water), tuner/data/robust_ranges.yaml and the measurement filters
# (tuner/data/filter_ranges.yaml); the gain check on, warm-started from
# tuner/data/starts/ts_flc_unfiltered.yaml and ts_flc_quiet.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 18.90250127904948
# nominal tracking score: 1.0901522442437304
# HPSO-tuned ts_flc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 18.9025, seed 1, results ts_flc_robust_seed1.jsonl.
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
        r: 4.558465168149319
      integral:
        ki: 0.3824398654332458
    cascade_depth:
      ts_flc:
        r: -1.7891862170491175
      integral:
        ki: -0.05010495857328386
    cascade_pitch:
      ts_flc:
        r: -0.5223573656889253
    yaw_rate_ff_gain: 0.7828695564552796
    yaw_filter_tau: 0.0
    depth_filter_tau: 0.0
    pitch_filter_tau: 0.0
