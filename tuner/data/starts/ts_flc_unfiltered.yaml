# A warm start of a robust tuning (auv-tuner tune --start-from): the robust set of a tuning
# without measurement filters (python -m auv_studies.verdict, seeds 1-3 at 10 x 10, the best
# the runtime gain check accepts), kept here as it was shipped; its header follows.
# Robust T-S FLC set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 10 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water) and tuner/data/robust_ranges.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 19.149553852543598
# nominal tracking score: 1.4527131192711953
# HPSO-tuned ts_flc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 19.1496, seed 2, results ts_flc_robust_seed2.jsonl.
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
        r: 5.977805736234334
      integral:
        ki: 0.3091257352816046
    cascade_depth:
      ts_flc:
        r: -1.9424175765990612
      integral:
        ki: -0.006394048976512587
    cascade_pitch:
      ts_flc:
        r: -0.5240032110666077
    yaw_rate_ff_gain: 1.1895873657344527
