# A warm start of a robust tuning (auv-tuner tune --start-from): the robust set of a tuning
# without measurement filters (python -m auv_studies.verdict, seeds 1-3 at 10 x 10, the best
# the runtime gain check accepts), kept here as it was shipped; its header follows.
# Robust SIFOFLC set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 10 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water) and tuner/data/robust_ranges.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 32.41873879468719
# nominal tracking score: 1.01068219567424
# HPSO-tuned sifoflc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 32.4187, seed 1, results sifoflc_robust_seed1.jsonl.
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
        alpha: 0.4744489669559813
        r: 14.381807383919773
      integral:
        ki: 0.48604905663301995
    cascade_depth:
      sifoflc:
        alpha: 1.3219987033710288
        r: -0.5271924098623813
      integral:
        ki: -0.16350396069969436
    cascade_pitch:
      sifoflc:
        alpha: 0.6220004829658832
        r: -2.0398766051957105
    yaw_rate_ff_gain: 0.22436038558523713
