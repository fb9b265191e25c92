# FOPID working set for Prestero's REMUS-100 (not the paper's Table 3; see docs/stability.md).
# Cascade depth -> pitch command -> stern plane: the outer stage is a PI (lam = 1, Oustaloup
# integrator, conditional-integration anti-windup at the 20 deg pitch limit), the inner stage a
# PD^1.4 on the pitch error; the heading law is a PID^1.2 with anti-windup. The paper's Table 3
# depth FOPID (direct structure) holds the stern plane at +-13.8 deg 99 % of the time in a
# +-11 deg pitch limit cycle. Oustaloup N = 4 on [0.001, 1000] rad/s (direct form) and
# fin_limit = 13.8 deg are the code defaults. Signs: tracking.py (cascade stages r < 0 pattern).
# Chosen by linear analysis (modulus margin at the fin over 10-100 Hz) and spiral missions:
#   python -m auv_studies.stability      (linear margins, 20 Hz mission table)
#   python -m auv_studies.control_rate   (10/20/50/100 Hz mission table)
# Key figures (300 s spiral, 20 Hz): depth error 0.001 m RMS over the last 200 s, yaw error
# 0.001 deg RMS, U = 1.533 m/s, peak pitch 6.1 deg, stern at the limit 0.1 % of the time (first
# second only), no fin chatter; cascade modulus margin 0.57 / 0.74 at 10 / 20 Hz.
/**:
  ros__parameters:
    controller_type: fopid
    structure: cascade
    control_period: 0.05
    pitch_limit: 0.3490658503988659
    heading:
      fopid:
        kp: 5.0
        ki: 1.0
        kd: 2.0
        lam: 1.0
        mu: 1.2
        anti_windup: clamp
    cascade_depth:
      fopid:
        kp: -1.5
        ki: -0.1
        kd: 0.0
        lam: 1.0
        mu: 1.0
        anti_windup: clamp
    cascade_pitch:
      fopid:
        kp: -0.6
        ki: 0.0
        kd: -1.4
        lam: 1.0
        mu: 1.4
