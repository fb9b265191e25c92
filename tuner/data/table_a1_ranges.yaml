# HPSO search ranges [low, high] per controller and axis, keyed by the controller config field
# names (auv_control_node: SifoflcConfig, FopidConfig, TsFlcConfig; lam = FOPID integral order).
source: "Fractal Fract. 2022, 6(9), 519, Appendix A, Table A1 (Searching range of parameters for three control systems)"
note: "Established by the authors through trial and error. The paper states no units; here r is in rad and gains are in rad per unit of axis error (m for depth, rad for heading)."
sifoflc:
  heading:
    alpha: [0.1, 1.5]
    r: [5.0, 150.0]
  depth:
    alpha: [0.1, 1.5]
    r: [-150.0, -5.0]
fopid:
  heading:
    kp: [0.0, 20.0]
    ki: [0.0, 20.0]
    kd: [0.0, 10.0]
    lam: [0.1, 1.5]
    mu: [0.1, 1.5]
  depth:
    kp: [-20.0, 0.0]
    ki: [-20.0, 0.0]
    kd: [-50.0, 0.0]
    lam: [0.1, 1.5]
    mu: [0.1, 1.5]
ts_flc:
  heading:
    r: [0.0, 150.0]
  depth:
    r: [-150.0, 0.0]
