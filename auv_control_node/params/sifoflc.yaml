# SIFOFLC parameters tuned by HPSO: paper Table 3 ("Controller parameters optimized by HPSO
# algorithm"), Fractal Fract. 2022, 6(9), 519, Sect. 4.2. Only alpha and r were tuned; every other
# field (lam = 1, input_gain = 1, breakpoints, singletons, S-shaped end sets, Oustaloup N = 4 on
# [0.001, 1000] rad/s, direct form, fin_limit = 13.8 deg) keeps its code default.
# One file serves both controller nodes: ROS exposes the sections as heading.sifoflc.alpha, ...
/**:
  ros__parameters:
    controller_type: sifoflc
    heading:
      sifoflc:
        alpha: 1.08
        r: 131.02
    depth:
      sifoflc:
        alpha: 1.21
        r: -102.50
