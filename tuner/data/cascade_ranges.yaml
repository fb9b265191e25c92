# HPSO search ranges [low, high] of the two stages of the cascade depth structure, keyed like
# table_a1_ranges.yaml: controller type -> stage -> config field. A cascade tuning searches the
# heading axis over its Table A1 range and the depth axis over these two stages.
source: >-
  This project, not the paper (the paper tunes the direct structure only, Table A1). Each range
  follows from the stage's physical output and the Table A1 range of the loop it resembles, and
  was checked on the 300 s spiral dive with tuner.mission (Table 3 heading gains).
note: >-
  Both stages use the depth sign pattern (gains <= 0, r < 0), see auv_control_node.tracking:
  theta_cmd = +u_outer, delta_s = +u_inner. Orders (alpha, lam, mu) keep Table A1's [0.1, 1.5].
  cascade_depth maps the depth error e_z [m] to a pitch command [rad], clipped at the node's
  pitch_limit (default 20 deg = 0.349 rad) instead of the fin limit. The spiral needs about
  3.7 deg of nose-down pitch to descend 0.1 m/s at 1.54 m/s, so |r| (the command at full fuzzy
  output |u0| = 1) starts at 0.1 rad = 5.7 deg (0.05 rad lost the track by about 10 m); |r| above
  about 6x the pitch limit only narrows the linear band (slope about |r|/sqrt(2) rad/m), so the
  range ends at 2.0 rad. Outer FOPID gains are in rad/m (kp: the pitch limit at 0.2 m of error
  or more), rad/(m s^lam) (ki: a slow trim integral) and rad s^mu/m (kd: up to 0.5 rad per
  0.1 m/s of depth rate). cascade_pitch maps the pitch error [rad] to the stern plane [rad]
  (fin limit 13.8 deg = 0.241 rad): an angle-to-fin loop like the heading loop, so Table A1's
  heading magnitudes with the depth sign. The lower end of the SIFOFLC |r| is extended from 5
  to 0.3 rad, just above the fin limit so that the stage can still command a full fin (T-S: to
  0, as Table A1 does), so that the moderate gains of a well-damped pitch loop are inside the
  box rather than on its edge: the working cascade sets of auv_control_node/params/
  *_cascade.yaml (inner SIFOFLC r = -1.2, T-S r = -0.7, FOPID kp = -0.6, kd = -1.4; outer
  r = -1.5 / -1.0, FOPID kp = -1.5, ki = -0.1) and the test-only PD cascade of
  tests/sim/test_spiral_convergence.py (3 rad/rad) all lie inside.
  Check (tuner.mission, 300 s, Table 3 heading): all 16 corners of the SIFOFLC cascade box
  finished without divergence (worst depth error 9.4 m, at outer |r| = 0.1 with inner
  |r| = 0.3); 12 random FOPID points all finished, some far off the track (up to 29 m), which is
  for the search to sort out.
sifoflc:
  cascade_depth:
    alpha: [0.1, 1.5]
    r: [-2.0, -0.1]
  cascade_pitch:
    alpha: [0.1, 1.5]
    r: [-150.0, -0.3]
fopid:
  cascade_depth:
    kp: [-2.0, 0.0]
    ki: [-0.5, 0.0]
    kd: [-5.0, 0.0]
    lam: [0.1, 1.5]
    mu: [0.1, 1.5]
  cascade_pitch:
    kp: [-20.0, 0.0]
    ki: [-20.0, 0.0]
    kd: [-10.0, 0.0]
    lam: [0.1, 1.5]
    mu: [0.1, 1.5]
ts_flc:
  cascade_depth:
    r: [-2.0, 0.0]
  cascade_pitch:
    r: [-150.0, 0.0]
