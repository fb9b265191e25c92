# Search ranges of the measurement filters (auv_control_node/measurement_filter.py) when a tuning
# searches them (auv-tuner tune --filters; tuner.search.space.build_space(..., filters=True)),
# this project's, not the paper's: first-order low-passes on the measured yaw (heading
# controller), depth and pitch (depth controller), tau = 0 meaning unfiltered.
source: >-
  This project (not the paper). The spiral's references move slowly (yaw rate 0.042 rad/s,
  depth rate 0.1 m/s) and the loops' crossovers sit near 0.2-1 rad/s (auv_studies.linear), so a
  filter slower than about 1 s on the outer measurements (yaw, depth) or 0.3 s on the inner one
  (pitch) costs phase the loops do not have; the upper ends reach twice that so the search can
  find the edge. At the 20 Hz control rate a 1 s filter cuts white measurement noise by
  sqrt(a / (2 - a)) = 0.16 (a = 1 - exp(-0.05)).
note: >-
  Sections name the controller node's axis whose run settings (AxisConfig fields) they hold.
heading:
  yaw_filter_tau: [0.0, 2.0]
depth:
  depth_filter_tau: [0.0, 3.0]
  pitch_filter_tau: [0.0, 0.6]
