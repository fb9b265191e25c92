# Two-input T-S FLC working set for Prestero's REMUS-100 (not the paper's Table 3; see
# docs/stability.md). Cascade depth -> pitch command -> stern plane, each stage a T-S FLC. Besides
# the output scale r (the paper's only tuned parameter), the rate normalisation k_edot is set per
# stage (0.5 outer: less depth-rate action, which the RHP zero of z/delta_s punishes; 2.0 inner:
# more pitch-rate damping against the Munk-unstable heave-pitch pair). k_e = 1, breakpoints,
# singletons, S-shaped end sets and fin_limit = 13.8 deg keep their code defaults.
# Chosen by linear analysis (modulus margin at the fin over 10-100 Hz) and spiral missions:
#   python -m auv_studies.stability      (linear margins, 20 Hz mission table)
#   python -m auv_studies.control_rate   (10/20/50/100 Hz mission table)
# Key figures (300 s spiral, 20 Hz): depth error 0.083 m RMS over the last 200 s (no integral
# action), yaw error 0.323 deg RMS, U = 1.533 m/s, peak pitch 4.9 deg, no fin saturation, no fin
# chatter; cascade modulus margin 0.38 / 0.58 at 10 / 20 Hz.
/**:
  ros__parameters:
    controller_type: ts_flc
    structure: cascade
    control_period: 0.05
    pitch_limit: 0.3490658503988659
    heading:
      ts_flc:
        r: 4.0
    cascade_depth:
      ts_flc:
        r: -1.0
        k_edot: 0.5
    cascade_pitch:
      ts_flc:
        r: -0.7
        k_edot: 2.0
