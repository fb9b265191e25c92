# Widened ranges of a robust tuning (auv-tuner tune --robust-ranges; build_space(...,
# robust_ranges=True)), this project's, not the paper's: they replace the named fields' ranges of
# the Table A1 / cascade files and leave every other range as it is.
source: >-
  This project (not the paper). The SIFOFLC heading law's smallest r in Table A1 (5 rad) gives a
  small-signal yaw-error-to-rudder gain of 5.8-8.9 rad/rad (alpha 0.1, 0.01-63 rad/s;
  auv_control_node.linear): 0.5-1 deg of compass noise then moves the rudder by 4-9 deg (1 sigma)
  at 20 Hz, at its 13.8 deg limit for much of a noisy run whatever else is tuned. The lower end
  is extended to 0.3 rad (gain 0.35-0.53 rad/rad), as cascade_ranges.yaml extends the inner
  pitch stage's, so that a noise-tolerant heading law is inside the box. FOPID (kp, kd from 0)
  and T-S FLC (r from 0) reach low heading gains within Table A1 already.
sifoflc:
  heading:
    r: [0.3, 150.0]
