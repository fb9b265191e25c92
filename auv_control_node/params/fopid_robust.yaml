# Robust FOPID set (python -m auv_studies.verdict --ship): the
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
# tuner/data/starts/fopid_unfiltered.yaml, _quiet.yaml and _damped.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 15.5803779981889
# nominal tracking score: 0.9622976838690827
# HPSO-tuned fopid parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 15.5804, seed 2, results fopid_robust_seed2.jsonl.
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
        kp: 0.9684358774310412
        ki: 0.8266465102778366
        kd: 5.466505926378586
        lam: 0.9268877525674405
        mu: 0.49861811701901304
      integral:
        ki: 0.016150919105208623
    cascade_depth:
      fopid:
        kp: -0.0937220619772343
        ki: -0.042241717209053134
        kd: -0.41219626984356467
        lam: 0.8640373263928653
        mu: 0.24725036419030522
      integral:
        ki: -0.056234124281562554
    cascade_pitch:
      fopid:
        kp: -2.3741021016095094
        ki: 0.0
        kd: -0.09731121592768455
        lam: 1.369650695258091
        mu: 0.8219841392789922
    yaw_rate_ff_gain: 0.4039720610143739
    yaw_filter_tau: 0.8454949281312787
    depth_filter_tau: 1.3101174071927002
    pitch_filter_tau: 0.22223621623301332
    yaw_rate_damping: 2.388086991388973
    pitch_rate_damping: 1.029058254476865
