# A warm start of a robust tuning (auv-tuner tune --start-from): the robust set of a tuning
# without measurement filters (python -m auv_studies.verdict, seeds 1-3 at 10 x 10, the best
# the runtime gain check accepts), kept here as it was shipped; its header follows.
# Robust FOPID set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 10 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water) and tuner/data/robust_ranges.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 19.439449957334208
# nominal tracking score: 1.2123008210814419
# HPSO-tuned fopid parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 19.4394, seed 1, results fopid_robust_seed1.jsonl.
# Holds the tuned fields only; the tuning took the others from the graph's controller
# files. Load it with --params-file on both controllers, after those files.
/**:
  ros__parameters:
    controller_type: fopid
    structure: cascade
    feedforward: true
    feedforward_speed: 1.5436
    heading:
      fopid:
        kp: 20.0
        ki: 8.729306237371935
        kd: 7.760147989971215
        lam: 0.12903659766331416
        mu: 1.488650682184025
      integral:
        ki: 0.156489353629591
    cascade_depth:
      fopid:
        kp: -0.047542062912225964
        ki: -0.2799801805135478
        kd: -0.3155492172881874
        lam: 0.9815122265137132
        mu: 0.1
      integral:
        ki: -0.024093815735403562
    cascade_pitch:
      fopid:
        kp: -6.199271106301357
        ki: -14.505878497108604
        kd: -5.653191827467568
        lam: 0.10931296878819652
        mu: 1.481605540729404
    yaw_rate_ff_gain: 0.4202802899704137
