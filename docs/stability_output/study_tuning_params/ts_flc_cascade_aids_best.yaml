# auv_studies.equal_terms (python -m auv_studies.tuning): ts_flc, cascade, aids setting 'aids', the best of seeds 1, 2, 3, 4, 5.
# Load after auv_control_node/params/ts_flc_cascade.yaml then aids.yaml: the untuned fields come from them (as
# the tuning evaluated it), not from the code defaults of the tuner's lines below.
# HPSO-tuned ts_flc parameters (cascade structure): paper
# Sect. 4.1 HPSO, Table A1 ranges + tuner/data/cascade_ranges.yaml.
# Best Eq. 12 fitness 7.45198, seed 3, results ts_flc_cascade_aids_seed3.jsonl.
# Untuned fields keep their code defaults. Load with --params-file on both controllers.
/**:
  ros__parameters:
    controller_type: ts_flc
    structure: cascade
    heading:
      ts_flc:
        r: 6.229092067022065
    cascade_depth:
      ts_flc:
        r: -1.9609107591540942
    cascade_pitch:
      ts_flc:
        r: -0.9855922973670929
