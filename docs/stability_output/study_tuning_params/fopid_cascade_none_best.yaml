# auv_studies.equal_terms (python -m auv_studies.tuning): fopid, cascade, aids setting 'none', the best of seeds 1, 2, 3, 4, 5.
# Load after auv_control_node/params/fopid_cascade.yaml: the untuned fields come from them (as
# the tuning evaluated it), not from the code defaults of the tuner's lines below.
# HPSO-tuned fopid parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best Eq. 12 fitness 7.34645, seed 5, results fopid_cascade_none_seed5.jsonl.
# Untuned fields keep their code defaults. Load with --params-file on both controllers.
/**:
  ros__parameters:
    controller_type: fopid
    structure: cascade
    heading:
      fopid:
        kp: 13.542627405790995
        ki: 18.299683814748914
        kd: 7.571866638923177
        lam: 0.9632072292926432
        mu: 0.8016175048632322
    cascade_depth:
      fopid:
        kp: -0.9641114833078505
        ki: -0.18416371409197177
        kd: -0.16541108024613896
        lam: 1.4300251886382358
        mu: 0.1
    cascade_pitch:
      fopid:
        kp: -2.59649358456331
        ki: -3.255288864523678
        kd: -7.045322850933056
        lam: 0.10157541248895917
        mu: 1.0862814339085487
