# FOPID (PI^lambda D^mu) parameters tuned by HPSO: paper Table 3 ("Controller parameters optimized
# by HPSO algorithm"), Fractal Fract. 2022, 6(9), 519, Sect. 4.2. lam is the integral order lambda,
# mu the derivative order. Oustaloup N = 4 on [0.001, 1000] rad/s, direct form, no anti-windup and
# fin_limit = 13.8 deg are the code defaults. Floats are written as floats (0.0) so ROS types
# them as doubles. One file serves both controller nodes (heading.fopid.kp, ...).
/**:
  ros__parameters:
    controller_type: fopid
    heading:
      fopid:
        kp: 19.88
        ki: 18.69
        kd: 2.96
        lam: 0.10
        mu: 1.11
    depth:
      fopid:
        kp: -15.50
        ki: 0.0
        kd: -50.0
        lam: 1.5
        mu: 1.12
