# auv_studies.equal_terms (python -m auv_studies.tuning): sifoflc, cascade, aids setting 'none', the best of seeds 1, 2, 3, 4, 5.
# Load after auv_control_node/params/sifoflc_cascade.yaml: the untuned fields come from them (as
# the tuning evaluated it), not from the code defaults of the tuner's lines below.
# HPSO-tuned sifoflc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best Eq. 12 fitness 15.3993, seed 4, results sifoflc_cascade_none_seed4.jsonl.
# Untuned fields keep their code defaults. Load with --params-file on both controllers.
/**:
  ros__parameters:
    controller_type: sifoflc
    structure: cascade
    heading:
      sifoflc:
        alpha: 0.7276349935495677
        r: 36.052089281554736
    cascade_depth:
      sifoflc:
        alpha: 0.10000872395519565
        r: -1.9310657002855276
    cascade_pitch:
      sifoflc:
        alpha: 1.446123803257946
        r: -2.4803599305061628
