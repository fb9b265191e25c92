# Robust FOPID set (python -m auv_studies.verdict --ship): the
# robust tuning's best of seeds 1, 2, 3, 10 x 20 (a reduced run): the lowest
# training score among the seeds' bests the nodes' runtime gain check accepts
# (auv_control_node.safety); objective tracking with the fin constraints over the 8
# training scenarios (tuner/data/scenarios/training.yaml), their mean.
# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the
# speed through the water), tuner/data/robust_ranges.yaml and the measurement filters
# (tuner/data/filter_ranges.yaml); the gain check on, warm-started from
# tuner/data/starts/fopid_unfiltered.yaml and fopid_quiet.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 18.964926670887987
# nominal tracking score: 1.341143366320354
# HPSO-tuned fopid parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 18.9649, seed 1, results fopid_robust_seed1.jsonl.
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
        kp: 17.320947954767405
        ki: 1.4690270774824798
        kd: 6.939415636177517
        lam: 0.16972346578665493
        mu: 1.497439197385007
      integral:
        ki: 0.1658578569266075
    cascade_depth:
      fopid:
        kp: -0.04551471513171563
        ki: -0.0912594778431764
        kd: 0.0
        lam: 0.5713458037568054
        mu: 0.10441119720162573
      integral:
        ki: -0.032030038335412764
    cascade_pitch:
      fopid:
        kp: -4.231208668232387
        ki: -13.214244941243473
        kd: -5.512574394377096
        lam: 0.10235446315184835
        mu: 1.4849219081088632
    yaw_rate_ff_gain: 0.4496076844366658
    yaw_filter_tau: 0.00020924071097675677
    depth_filter_tau: 0.00015345925003234197
    pitch_filter_tau: 0.0
