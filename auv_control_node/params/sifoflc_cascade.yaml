# SIFOFLC working set for Prestero's REMUS-100 (not the paper's Table 3; see docs/stability.md).
# The paper's direct structure (depth error -> stern plane) cannot be stabilised by any r for
# alpha in the paper's range [0.1, 1.5] (RHP zero of z/delta_s at +6.78 rad/s, Munk-unstable
# heave-pitch pair); this set uses the cascade depth -> pitch command -> stern plane instead,
# each stage a SIFOFLC with its own alpha and r. lam = 1, input_gain = 1, breakpoints,
# singletons, S-shaped end sets, Oustaloup N = 4 on [0.001, 1000] rad/s (direct form) and
# fin_limit = 13.8 deg keep their code defaults (the paper's); pitch_limit = 20 deg.
# Signs: tracking.py (heading r > 0; cascade stages use the depth pattern r < 0).
# Chosen by linear analysis (modulus margin at the fin over 10-100 Hz) and spiral missions:
#   python -m auv_studies.stability      (linear margins, 20 Hz mission table)
#   python -m auv_studies.control_rate   (10/20/50/100 Hz mission table)
# Key figures (300 s spiral, 20 Hz): depth error 0.074 m RMS over the last 200 s (no integral
# action: the ramp needs about -4 deg of pitch), yaw error 0.228 deg RMS, U = 1.533 m/s, peak
# pitch 5.8 deg, stern at the limit 0.1 % of the time (first second only), no fin chatter;
# cascade modulus margin 0.44 / 0.61 / 0.74 at 10 / 20 / 100 Hz.
/**:
  ros__parameters:
    controller_type: sifoflc
    structure: cascade
    control_period: 0.05
    pitch_limit: 0.3490658503988659
    heading:
      sifoflc:
        alpha: 0.8
        r: 8.0
    cascade_depth:
      sifoflc:
        alpha: 0.6
        r: -1.5
    cascade_pitch:
      sifoflc:
        alpha: 1.4
        r: -1.2
