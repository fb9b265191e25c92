# auv_studies.equal_terms (python -m auv_studies.tuning): sifoflc, cascade, aids setting 'aids', the best of seeds 1, 2, 3, 4, 5.
# Load after auv_control_node/params/sifoflc_cascade.yaml then aids.yaml: the untuned fields come from them (as
# the tuning evaluated it), not from the code defaults of the tuner's lines below.
# HPSO-tuned sifoflc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best Eq. 12 fitness 6.95021, seed 3, results sifoflc_cascade_aids_seed3.jsonl.
# Untuned fields keep their code defaults. Load with --params-file on both controllers.
/**:
  ros__parameters:
    controller_type: sifoflc
    structure: cascade
    heading:
      sifoflc:
        alpha: 0.8947605280698303
        r: 8.27459772229961
    cascade_depth:
      sifoflc:
        alpha: 0.1
        r: -0.16429015272031294
    cascade_pitch:
      sifoflc:
        alpha: 0.6226719918039698
        r: -41.65300065561141
