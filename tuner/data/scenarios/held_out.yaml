# The held-out scenarios (tuner.scenarios): what a tuning is judged on, never what it is scored
# on. Other coefficient draws (seeds 201-203), other current directions (135, 225, 270 deg),
# other noise seeds (the same sensor), slower fins, sensor latency, and the thesis ballast alone
# (the one deterministic condition also in training.yaml: its check compares it with nominal).
source: >-
  this project's off-nominal conditions, drawn apart from training.yaml: the thesis ballast
  B - W = +7 N (Prestero 2001, Table 2.3); currents of 0.3 m/s; 5 cm / 1 deg odometry noise,
  0.2 deg/s rate gyro noise (about six times the white noise of a 0.01 deg/s/sqrt(Hz) MEMS gyro
  sampled at the 20 Hz odometry rate) and one tick of latency; +-20 % hydrodynamic
  coefficients
scenarios:
  ballast_thesis:
    note: B - W = +7 N alone
    physics: {ballast: thesis}
  current_030_from_135:
    note: a 0.3 m/s horizontal current from 135 deg
    current: {speed: 0.3, from_deg: 135.0}
  ballast_current_270:
    note: B - W = +7 N in a 0.3 m/s current from 270 deg
    physics: {ballast: thesis}
    current: {speed: 0.3, from_deg: 270.0}
  fins_slow:
    note: fin servo lag 0.15 s and rate limit 15 deg/s
    physics: {fin_time_constant: 0.15, fin_rate_limit: 0.2617993877991494}
  noise_latency:
    note: >-
      depth noise 5 cm, heading 1 deg, pitch 0.3 deg, body rates 0.2 deg/s (1 sigma), rate gyro
      bias 0.05 deg/s on q and r, one tick of latency, seed 23
    sensors:
      depth_noise: 0.05
      yaw_noise: 0.017453292519943295
      pitch_noise: 0.005235987755982988
      rate_noise: 0.003490658503988659
      rate_bias: [0.0, 0.0008726646259971648, -0.0008726646259971648]
      latency_ticks: 1
      seed: 23
  coefficients_c:
    note: every hydrodynamic coefficient x U(0.8, 1.2), seed 201
    coefficients:
      draw: {spread: 0.2, seed: 201}
  coefficients_d:
    note: every hydrodynamic coefficient x U(0.8, 1.2), seed 202
    coefficients:
      draw: {spread: 0.2, seed: 202}
  coefficients_noise_225:
    note: >-
      coefficients x U(0.8, 1.2) seed 203, 3 cm / 0.5 deg / 0.1 deg/s noise seed 31, 0.3 m/s
      from 225 deg
    current: {speed: 0.3, from_deg: 225.0}
    sensors:
      depth_noise: 0.03
      yaw_noise: 0.008726646259971648
      rate_noise: 0.0017453292519943296
      seed: 31
    coefficients:
      draw: {spread: 0.2, seed: 203}
