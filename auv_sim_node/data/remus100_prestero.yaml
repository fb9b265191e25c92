# REMUS-100 vehicle model: Prestero (2001) coefficients and vehicle parameters.
#
# Purpose: the single source of every number of the 6-DOF model in auv_sim_node/dynamics.py
# (paper Sect. 2, Eqs. 1-4; Prestero 2001, Eqs. 3.8, 4.2-4.3, 6.7-6.9). load_vehicle() reads this
# file with yaml.safe_load, requires every VehicleParams field, checks each unit string against the
# one the field declares and rejects non-finite values. No code contains these numbers.
#
# Source: T. Prestero, "Verification of a Six-Degree of Freedom Simulation Model for the REMUS
# Autonomous Underwater Vehicle", S.M. thesis, MIT/WHOI, 2001, hdl.handle.net/1721.1/65068.
# Coefficients are the Appendix B set (Tables B.1/B.2), i.e. the values the thesis's own
# simulator ran, which already include the Sect. 8.1.2 / Table 8.2 adjustment factors.
# Table numbers follow the public transcription markaren/threepp remus100_spec.json.
#
# Frames and sign conventions:
# * Earth frame NED (x north, y east, z down); body frame FSD (x forward, y starboard, z down).
# * Body origin = centre of buoyancy (CB), 0.611 m aft of the nose; so xb = yb = zb = 0.
#   CG relative to CB: (xg, yg, zg) = (0, 0, +0.0196) m, i.e. 19.6 mm below the CB.
# * State: NED position (x, y, z), ZYX Euler angles (phi, theta, psi), body velocities
#   (u, v, w) and rates (p, q, r). Angles in rad, SI units throughout.
# * Stern planes delta_s > 0: trailing edge down -> nose DOWN (Z_uuds < 0, M_uuds < 0).
# * Rudder delta_r > 0: trailing edge to port -> nose to PORT, r < 0 (Y_uudr > 0, N_uudr < 0),
#   as documented in auv_contract/interface.py. (MSS/PythonVehicleSimulator use the opposite.)
# * Propeller torque K_prop < 0 rolls the vehicle to port: steady phi = asin(K_prop/(zg W)).
#
# Units: the thesis prints some units inconsistently (e.g. "kg m/rad" for the q^2 coefficient
# X_qq). Each unit here is the dimensionally consistent one for the term the coefficient
# multiplies (force or moment divided by the velocity product, rad written out); the values are
# unchanged.
#
# Format: one entry per field, {value, unit, bounds, source, note}; "note" says which value is taken
# where copies of the thesis disagree, and why. load_vehicle() refuses a value outside its
# "bounds: [lo, hi]" (naming file, key, value and bounds): a finite but absurd coefficient would
# otherwise make the state NaN within a tick. The bounds are physical, not fitted:
# * sign: inertias, weight, buoyancy, lengths, fin area and thrust are positive; the axial,
#   crossflow and roll drag terms on their own axis (X_u|u|, Y_v|v|, Z_w|w|, K_p|p|, M_q|q|,
#   N_r|r|) are dissipative and the diagonal added masses (X_udot ... N_rdot) are negative, so
#   both are <= 0; cross terms have no physical sign and get symmetric bounds;
# * magnitude: 20 times the value here, 20 being the largest adjustment factor between the
#   derived and the simulated coefficients (Table 8.2 / App. B: M_q|q| -9.40 -> -188) and above
#   every other copy cited in the notes (Y_v|v| and Z_w|w| x10, K_p|p| x10);
# * geometry: CG/CB offsets within the hull (|x| <= L/2 = 0.665 m, |y|, |z| <= d/2 = 0.0955 m),
#   the fin post aft of the CB within the hull length, lift slope <= 2 pi (thin-airfoil theory),
#   fin angle <= 90 deg, g within Earth's 9.78-9.83 m/s^2, rho from fresh to dense sea water.
# Edit a copy of this file to try another vehicle; widen bounds there, with a reason in "note".

# ---- Vehicle parameters -----------------------------------------------------------------------
W:
  value: 299.0
  unit: N
  bounds: [0.0, 5980.0]
  source: "Prestero 2001, Table 2.3"
  note: "Weight. Some ports use 305 N. Mass is derived in code as m = W/g = 30.479 kg."
B:
  value: 306.0
  unit: N
  bounds: [0.0, 6120.0]
  source: "Prestero 2001, Table 2.3"
  note: >-
    Buoyancy. Table 2.3 prints 306 N, Table A.1 prints 308 N (ports also use 310 N). Taken: 306 N
    (Table 2.3, as threepp and scrimmage): B - W = +7 N matches the thesis's 1.5 lb positive
    buoyancy (Sect. 2.4, 7.4.2). This is the "thesis" ballast; with_ballast(p, "neutral") sets
    B = W, the configuration in which X_prop = 3.86 N gives sqrt(3.86/1.62) = 1.5436 m/s.
g:
  value: 9.81
  unit: m/s^2
  bounds: [9.7, 9.9]
  source: "assumed (not printed in Prestero 2001)"
  note: "Only used to derive the mass m = W/g; 9.81 gives Prestero's 30.48 kg (ports with 9.8 get 30.51)."
rho:
  value: 1030.0
  unit: kg/m^3
  bounds: [990.0, 1050.0]
  source: "Prestero 2001, Table A.1"
  note: "Sea water density. Documentation only: the coefficients below are already dimensional."
L:
  value: 1.33
  unit: m
  bounds: [0.0, 26.6]
  source: "Prestero 2001, Table 2.1"
  note: "Hull length (1.3327 m by the Myring profile). Documentation only."
d:
  value: 0.191
  unit: m
  bounds: [0.0, 3.82]
  source: "Prestero 2001, Table 2.1"
  note: "Hull diameter. Documentation only."
Ixx:
  value: 0.177
  unit: kg m^2
  bounds: [0.0, 3.54]
  source: "Prestero 2001, Table 2.6"
  note: "About the CB (the body origin); products of inertia are zero."
Iyy:
  value: 3.45
  unit: kg m^2
  bounds: [0.0, 69.0]
  source: "Prestero 2001, Table 2.6"
  note: "About the CB."
Izz:
  value: 3.45
  unit: kg m^2
  bounds: [0.0, 69.0]
  source: "Prestero 2001, Table 2.6"
  note: "About the CB."
xg:
  value: 0.0
  unit: m
  bounds: [-0.665, 0.665]
  source: "Prestero 2001, Table 2.5"
  note: "CG relative to the CB."
yg:
  value: 0.0
  unit: m
  bounds: [-0.0955, 0.0955]
  source: "Prestero 2001, Table 2.5"
  note: "CG relative to the CB."
zg:
  value: 0.0196
  unit: m
  bounds: [-0.0955, 0.0955]
  source: "Prestero 2001, Table 2.5"
  note: "CG 19.6 mm below the CB. MSS/PVS use 0.02; one 3-DOF port has a sign/axis typo (Xcg = -1.96e-2)."
xb:
  value: 0.0
  unit: m
  bounds: [-0.665, 0.665]
  source: "Prestero 2001, Sect. 3.1 and Table 2.4"
  note: >-
    The body origin is the CB, so the CB offset is zero. Trap: -0.611 m is the CB position from
    the nose; one listing transcription puts it into the CB-origin hydrostatics, which is wrong.
yb:
  value: 0.0
  unit: m
  bounds: [-0.0955, 0.0955]
  source: "Prestero 2001, Sect. 3.1"
  note: "Origin at the CB."
zb:
  value: 0.0
  unit: m
  bounds: [-0.0955, 0.0955]
  source: "Prestero 2001, Sect. 3.1"
  note: "Origin at the CB."
fin_area:
  value: 0.00665
  unit: m^2
  bounds: [0.0, 0.133]
  source: "Prestero 2001, Table 2.2"
  note: "Planform area of one fin. Documentation only (Z_uuds = -0.902 * 0.5 rho cL_alpha S_fin)."
x_fin:
  value: -0.638
  unit: m
  bounds: [-1.33, 0.0]
  source: "Prestero 2001, Table 2.2"
  note: "Fin post x-position relative to the CB (a DSTO file uses -0.6827). M_uuds = -x_fin Z_uuds."
cL_alpha:
  value: 3.12
  unit: 1/rad
  bounds: [0.0, 6.2832]
  source: "Prestero 2001, Table 2.2"
  note: "Fin lift slope. Documentation only."
fin_limit_thesis:
  value: 0.23736
  unit: rad
  bounds: [0.0, 1.5708]
  source: "Prestero 2001, Table 2.2"
  note: >-
    13.6 deg, the thesis's maximum fin angle. NOT used by the simulator: the paper (Sect. 4) uses
    13.8 deg "in accordance with Prestero", and PhysicsConfig.fin_limit defaults to that
    (interface.FIN_LIMIT_DEFAULT), since reproducing the paper is the goal. The thesis listing
    clips positive angles only; the simulator clips symmetrically.
X_prop:
  value: 3.86
  unit: N
  bounds: [0.0, 77.2]
  source: "Prestero 2001, Table C.9"
  note: "Propeller thrust at 1500 rpm, constant. With X_uu: sqrt(3.86/1.62) = 1.5436 m/s (Table 8.1: 1.54 m/s)."
K_prop:
  value: -0.543
  unit: N m
  bounds: [-10.86, 10.86]
  source: "Prestero 2001, Table C.9, Sect. 4.6"
  note: "Propeller torque, constant. Rolls to port: asin(-0.543/(0.0196*299)) = -5.32 deg (measured -5.3 deg)."

# ---- Axial force X (Table B.1) ----------------------------------------------------------------
Xuu:
  value: -1.62
  unit: kg/m
  bounds: [-32.4, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Axial drag. Equals -0.5 rho cd A_f with cd = 0.110, although the text quotes a measured cd of
    0.27-0.30; taken as printed because with X_prop it gives the 1.54 m/s the thesis reports.
Xud:
  value: -0.930
  unit: kg
  bounds: [-18.6, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added mass."
Xwq:
  value: -35.5
  unit: kg/rad
  bounds: [-710.0, 710.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = Z_wdot."
Xqq:
  value: -1.93
  unit: kg m/rad^2
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = Z_qdot. Thesis prints the unit as kg m/rad."
Xvr:
  value: 35.5
  unit: kg/rad
  bounds: [-710.0, 710.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = -Y_vdot."
Xrr:
  value: -1.93
  unit: kg m/rad^2
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = -Y_rdot. Thesis prints the unit as kg m/rad."

# ---- Lateral force Y (Table B.1) --------------------------------------------------------------
Yvv:
  value: -1310.0
  unit: kg/m
  bounds: [-26200.0, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Crossflow drag. App. B prints -1310 (the derived Table 4.2 value -131 times the x10 of Table
    8.2); scrimmage, inkley and some 3-DOF ports use -131. Taken: -1310, the set the thesis ran.
Yrr:
  value: 0.632
  unit: kg m/rad^2
  bounds: [-12.64, 12.64]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Crossflow drag."
Yuv:
  value: -28.6
  unit: kg/m
  bounds: [-572.0, 572.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Body lift. Eq. 4.48 sums body and fin lift, Y_uvl + Y_uvf = -28.6 - 9.64 = -38.2, but Table
    B.1 prints -28.6 (body lift only), and all ports use it. Taken: -28.6 as printed.
Yvd:
  value: -35.5
  unit: kg
  bounds: [-710.0, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added mass."
Yrd:
  value: 1.93
  unit: kg m/rad
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added mass."
Yur:
  value: 5.22
  unit: kg/rad
  bounds: [-104.4, 104.4]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term plus fin lift: Y_ura -0.93 + Y_urf 6.15."
Ywp:
  value: 35.5
  unit: kg/rad
  bounds: [-710.0, 710.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = -Z_wdot."
Ypq:
  value: 1.93
  unit: kg m/rad^2
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = -Z_qdot. Thesis prints the unit as kg m/rad."
Yuudr:
  value: 9.64
  unit: kg/(m rad)
  bounds: [-192.8, 192.8]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Rudder lift. Sign: positive rudder (trailing edge to port) pushes the tail to starboard and
    yaws the nose to port (r < 0), as in interface.py. Some 3-DOF ports flip it (-9.64 with
    N_uudr = +6.15), i.e. the MSS/PVS rudder sign; Prestero's sign is kept.

# ---- Vertical force Z (Table B.1) -------------------------------------------------------------
Zww:
  value: -131.0
  unit: kg/m
  bounds: [-2620.0, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Crossflow drag. App. B and Table C.2 print -131 (NOT multiplied by the x10 of Table 8.2, so it
    is asymmetric with Y_vv = -1310); a DSTO file uses -1310. Taken: -131 as printed, the set the
    thesis simulator ran.
Zqq:
  value: -0.632
  unit: kg m/rad^2
  bounds: [-12.64, 12.64]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Crossflow drag."
Zuw:
  value: -28.6
  unit: kg/m
  bounds: [-572.0, 572.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Body lift; same remark as Y_uv (the sum with fin lift would be -38.2). Taken: -28.6 as printed."
Zwd:
  value: -35.5
  unit: kg
  bounds: [-710.0, 0.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added mass."
Zqd:
  value: -1.93
  unit: kg m/rad
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added mass."
Zuq:
  value: -5.22
  unit: kg/rad
  bounds: [-104.4, 104.4]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term plus fin lift: Z_uqa 0.93 + Z_uqf -6.15."
Zvp:
  value: -35.5
  unit: kg/rad
  bounds: [-710.0, 710.0]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = Y_vdot."
Zrp:
  value: 1.93
  unit: kg m/rad^2
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.1"
  note: "Added-mass cross term, = Y_rdot. The reference table prints the unit as kg/rad."
Zuuds:
  value: -9.64
  unit: kg/(m rad)
  bounds: [-192.8, 192.8]
  source: "Prestero 2001, App. B, Table B.1"
  note: >-
    Stern-plane lift, = 0.902 * 0.5 rho cL_alpha S_fin with the sign of a positive (trailing edge
    down) plane: upward force at the tail, nose down. Eq. 4.44 drops the 1/2; the printed value
    keeps it.

# ---- Roll moment K (Table B.2) ----------------------------------------------------------------
Kpp:
  value: -0.130
  unit: kg m^2/rad^2
  bounds: [-2.6, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: >-
    Roll drag. Derived value -1.30e-3, x100 in Table 8.2 = -0.130 (App. B). inkley uses -0.0013
    and Sarhadi -1.30. Taken: -0.130, the adjusted value the thesis ran.
Kpd:
  value: -0.0704
  unit: kg m^2/rad
  bounds: [-1.408, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: >-
    Roll added mass. Derived value -0.0141 (scrimmage), x5 in Table 8.2 = -0.0704 (App. B).
    Taken: -0.0704, the adjusted value the thesis ran.

# ---- Pitch moment M (Table B.2) ---------------------------------------------------------------
Mww:
  value: 3.18
  unit: kg
  bounds: [-63.6, 63.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Crossflow drag moment."
Mqq:
  value: -188.0
  unit: kg m^2/rad^2
  bounds: [-3760.0, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: >-
    Crossflow drag moment. Derived value -9.40; App. B prints -188 (x20) although Table 8.2 says
    x12.5 (-117.5), and threepp finds -117.5 or -94 fits the thesis's pitch step figures better.
    Taken: -188 as printed in App. B, the set every port uses; edit here to try the others.
Muw:
  value: 24.0
  unit: kg
  bounds: [-480.0, 480.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Munk moment 34.6 + body lift -4.47 + fin lift -6.15 (the Munk moment dominates: unstable)."
Mwd:
  value: -1.93
  unit: kg m
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added mass."
Mqd:
  value: -4.88
  unit: kg m^2/rad
  bounds: [-97.6, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added mass."
Muq:
  value: -2.00
  unit: kg m/rad
  bounds: [-40.0, 40.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added-mass cross term 1.93 + fin lift -3.93."
Mvp:
  value: -1.93
  unit: kg m/rad
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added-mass cross term."
Mrp:
  value: 4.86
  unit: kg m^2/rad^2
  bounds: [-97.2, 97.2]
  source: "Prestero 2001, App. B, Table B.2"
  note: >-
    Added-mass cross term, = K_pdot - N_rdot computed with the unadjusted K_pdot (-0.0141); with
    -0.0704 it would be 4.81. Taken: 4.86 as printed (what the thesis ran).
Muuds:
  value: -6.15
  unit: kg/rad
  bounds: [-123.0, 123.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Stern-plane moment, = -x_fin Z_uuds = -0.638 * 9.64; positive stern plane -> nose down."

# ---- Yaw moment N (Table B.2) -----------------------------------------------------------------
Nvv:
  value: -3.18
  unit: kg
  bounds: [-63.6, 63.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Crossflow drag moment."
Nrr:
  value: -94.0
  unit: kg m^2/rad^2
  bounds: [-1880.0, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Crossflow drag moment. Derived value -9.40, x10 in Table 8.2 = -94 (App. B). Taken: -94."
Nuv:
  value: -24.0
  unit: kg
  bounds: [-480.0, 480.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Munk moment -34.6 + body lift 4.47 + fin lift 6.15 (a 3-DOF port has the typo -2.4)."
Nvd:
  value: 1.93
  unit: kg m
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added mass."
Nrd:
  value: -4.88
  unit: kg m^2/rad
  bounds: [-97.6, 0.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added mass."
Nur:
  value: -2.00
  unit: kg m/rad
  bounds: [-40.0, 40.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added-mass cross term 1.93 + fin lift -3.93."
Nwp:
  value: -1.93
  unit: kg m/rad
  bounds: [-38.6, 38.6]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added-mass cross term."
Npq:
  value: -4.86
  unit: kg m^2/rad^2
  bounds: [-97.2, 97.2]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Added-mass cross term, = -(K_pdot - M_qdot) with the unadjusted K_pdot; taken as printed."
Nuudr:
  value: -6.15
  unit: kg/rad
  bounds: [-123.0, 123.0]
  source: "Prestero 2001, App. B, Table B.2"
  note: "Rudder moment, = x_fin Y_uudr; positive rudder (trailing edge to port) -> nose to port, r < 0."
