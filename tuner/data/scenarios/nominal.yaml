# The nominal run as a scenario set of one (tuner.scenarios): every condition as in the paper's
# mission (neutral ballast, still water, ideal fins and sensors, the packaged coefficients).
source: the paper's mission (Fractal Fract. 2022, Sect. 4) on Prestero's model, unchanged
scenarios:
  nominal:
    note: no off-nominal condition
