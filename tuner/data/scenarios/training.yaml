# The training scenarios of a robust tuning (tuner.scenarios; auv-tuner tune --scenario training):
# a particle is flown in each and the scores are aggregated (docs/tuning.md). One condition per
# scenario, so a score says what it is sensitive to. The held-out set (held_out.yaml) has other
# draws, other current directions, other noise seeds and harder fins: a set tuned here is judged
# there. Units: SI, angles in rad (as the simulator's parameters).
source: >-
  this project's off-nominal conditions: the thesis ballast B - W = +7 N (Prestero 2001,
  Table 2.3); fin servo lag and rate limit of an electric fin actuator; odometry noise of a
  pressure sensor, a compass and a MEMS rate gyro (0.2 deg/s); +-20 % hydrodynamic coefficients (the spread of the copies of
  Prestero's coefficients, auv_sim_node/data/remus100_prestero.yaml notes)
scenarios:
  nominal:
    note: the paper's conditions
  ballast_thesis:
    note: B - W = +7 N (positively buoyant, as the thesis's vehicle)
    physics: {ballast: thesis}
  current_030_from_060:
    note: a 0.3 m/s horizontal current from 060 deg
    current: {speed: 0.3, from_deg: 60.0}
  fins_lag:
    note: fin servo lag 0.1 s and rate limit 20 deg/s
    physics: {fin_time_constant: 0.1, fin_rate_limit: 0.3490658503988659}
  noise:
    note: >-
      depth noise 5 cm, heading 1 deg, pitch 0.3 deg, body rates 0.2 deg/s (1 sigma), one tick
      of latency, seed 11
    sensors:
      depth_noise: 0.05
      yaw_noise: 0.017453292519943295
      pitch_noise: 0.005235987755982988
      rate_noise: 0.003490658503988659
      latency_ticks: 1
      seed: 11
  coefficients_a:
    note: every hydrodynamic coefficient x U(0.8, 1.2), seed 101
    coefficients:
      draw: {spread: 0.2, seed: 101}
  coefficients_b:
    note: every hydrodynamic coefficient x U(0.8, 1.2), seed 102
    coefficients:
      draw: {spread: 0.2, seed: 102}
  initial_offset:
    note: starts 3 m deep and 20 deg off the reference heading
    physics: {initial_depth: 3.0, initial_yaw: 0.3490658503988659}
