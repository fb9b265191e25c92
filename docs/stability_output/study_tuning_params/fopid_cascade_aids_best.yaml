# auv_studies.equal_terms (python -m auv_studies.tuning): fopid, cascade, aids setting 'aids', the best of seeds 1, 2, 3, 4, 5.
# Load after auv_control_node/params/fopid_cascade.yaml then aids.yaml: the untuned fields come from them (as
# the tuning evaluated it), not from the code defaults of the tuner's lines below.
# HPSO-tuned fopid parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best Eq. 12 fitness 7.26612, seed 4, results fopid_cascade_aids_seed4.jsonl.
# Untuned fields keep their code defaults. Load with --params-file on both controllers.
/**:
  ros__parameters:
    controller_type: fopid
    structure: cascade
    heading:
      fopid:
        kp: 4.3210057670516955
        ki: 5.53854462790074
        kd: 9.504744251206672
        lam: 0.7210291828888795
        mu: 0.6686270062416049
    cascade_depth:
      fopid:
        kp: -0.33623095240199735
        ki: -0.27158421171797414
        kd: -0.07452802422986539
        lam: 0.18755291103905603
        mu: 0.6702703508922799
    cascade_pitch:
      fopid:
        kp: -8.533518763305057
        ki: -3.8515812867675137
        kd: -5.355748805561093
        lam: 0.31983271013636394
        mu: 0.7242310613030549
