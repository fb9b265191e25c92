# Robust SIFOFLC set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 20 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water), tuner/data/robust_ranges.yaml and the measurement filters
# (tuner/data/filter_ranges.yaml); the gain check on, warm-started from
# tuner/data/starts/sifoflc_unfiltered.yaml and sifoflc_quiet.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 17.867019263140413
# nominal tracking score: 1.833793679594201
# HPSO-tuned sifoflc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 17.867, seed 2, results sifoflc_robust_seed2.jsonl.
# Holds the tuned fields only; the tuning took the others from the graph's controller
# files. Load it with --params-file on both controllers, after those files.
/**:
  ros__parameters:
    controller_type: sifoflc
    structure: cascade
    feedforward: true
    feedforward_speed: 1.5436
    heading:
      sifoflc:
        alpha: 0.6358524975591171
        r: 2.40386659921368
      integral:
        ki: 0.049311525016975534
    cascade_depth:
      sifoflc:
        alpha: 0.1
        r: -0.15629320952072845
      integral:
        ki: -0.11562948082193036
    cascade_pitch:
      sifoflc:
        alpha: 0.810643516048532
        r: -2.3663607600347647
    yaw_rate_ff_gain: 0.5448489497669442
    yaw_filter_tau: 0.0461158290538087
    depth_filter_tau: 0.1909088671424918
    pitch_filter_tau: 0.08815244441479174
