# Two-input T-S FLC parameters tuned by HPSO: paper Table 3 ("Controller parameters optimized by
# HPSO algorithm"), Fractal Fract. 2022, 6(9), 519, Sect. 4.2. Only the output scale r was tuned;
# input gains k_e = k_edot = 1, breakpoints, singletons, S-shaped end sets and fin_limit = 13.8 deg
# keep their code defaults. One file serves both controller nodes (heading.ts_flc.r, ...).
/**:
  ros__parameters:
    controller_type: ts_flc
    heading:
      ts_flc:
        r: 33.20
    depth:
      ts_flc:
        r: -140.43
