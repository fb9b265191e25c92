# Robust SIFOFLC set (python -m auv_studies.verdict --ship): the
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
# tuner/data/starts/sifoflc_unfiltered.yaml, _quiet.yaml and _damped.yaml.
# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:
# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.
# training fitness (mean over the scenarios): 15.61390619514307
# nominal tracking score: 0.8824309316392496
# HPSO-tuned sifoflc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best fitness (tracking, the mean over training) 15.6139, seed 2, results sifoflc_robust_seed2.jsonl.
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
        alpha: 0.10235863500869516
        r: 4.270795056586265
      integral:
        ki: 0.058829667767662144
    cascade_depth:
      sifoflc:
        alpha: 0.24934523344852885
        r: -0.33864768972525133
      integral:
        ki: -0.07798822737106875
    cascade_pitch:
      sifoflc:
        alpha: 0.16048097586191876
        r: -2.6119578028213106
    yaw_rate_ff_gain: 0.4783514529423877
    yaw_filter_tau: 0.31241846966907355
    depth_filter_tau: 0.7940143452993189
    pitch_filter_tau: 0.24298361200581164
    yaw_rate_damping: 2.9096523358882522
    pitch_rate_damping: 1.5946700975834796
