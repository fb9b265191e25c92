# Objectives and constraints of a tuning, as data (auv_score.objectives). An objective is what a
# tuning minimises for one run; its constraints make a run infeasible, named when violated. The
# paper's Eq. 12 (eq12) stays the default of every tuning and has no constraint: the paper's
# reproduction is untouched. Units: SI, angles in rad; every quantity is measured on the true
# state (a bag's odom/truth when the sensor model is on) and the applied fin angles.
source: >-
  this project (docs/scoring.md, Objectives and constraints): the paper's Eq. 12 keeps no measure
  of a noisy run (its settling times reach the window and its vibration counts count the noise),
  and it does not exclude a saturated fin relay cycle; the tracking objective and the constraints
  below do
infeasible_offset: 100.0 # added to an infeasible run's score: above any feasible Eq. 12 (< 60)
window: 200.0 # [s] the steady window of the constraints: the last 200 s of the 300 s dive
relay:
  # What the studies count as a relay cycle: a fin at its limit more than at_limit of the steady
  # window while it still reverses (the paper's Table 3 depth laws: 98.7-99.9 %, 0.3 reversals/s).
  at_limit: 0.5
  reversals: 0.02 # [1/s]
  hysteresis: 0.06981317007977318 # [rad] 4 deg
objectives:
  eq12:
    kind: eq12
    note: the paper's Eq. 12 fitness over the metric set (auv_score/data/metrics.yaml)
    constraints: []
  eq12_constrained:
    kind: eq12
    note: Eq. 12 with the fin constraints (a relay cycle or a fin at its limit is infeasible)
    constraints: [stern_at_limit, rudder_at_limit, stern_reversals, rudder_reversals]
  tracking:
    kind: terms
    note: >-
      sum of ln(1 + x / scale) over the run: depth and yaw error RMS on the true state and the
      mean fin rate (it keeps measuring under noise: nothing is capped, no band is counted); with
      the fin constraints
    terms:
      - {name: z_rms, measure: rms, signal: e_z, scale: 0.01, unit: m}
      - {name: psi_rms, measure: rms, signal: e_psi, scale: 0.0017453292519943296, unit: rad}
      - {name: stern_rate, measure: mean_abs_rate, signal: stern, scale: 0.017453292519943295, unit: rad/s}
      - {name: rudder_rate, measure: mean_abs_rate, signal: rudder, scale: 0.017453292519943295, unit: rad/s}
    constraints: [stern_at_limit, rudder_at_limit, stern_reversals, rudder_reversals]
constraints:
  stern_at_limit:
    measure: limit_share
    signal: stern
    max: 0.01
    unit: "1"
    note: share of the steady window with the stern plane at its limit
  rudder_at_limit:
    measure: limit_share
    signal: rudder
    max: 0.01
    unit: "1"
    note: share of the steady window with the rudder at its limit
  stern_reversals:
    measure: reversals
    signal: stern
    max: 0.1
    hysteresis: 0.06981317007977318
    unit: 1/s
    note: >-
      reversals of the stern plane's motion by more than 4 deg (a swing, not sensor noise passed
      through), per second of the window
  rudder_reversals:
    measure: reversals
    signal: rudder
    max: 0.1
    hysteresis: 0.06981317007977318
    unit: 1/s
    note: >-
      reversals of the rudder's motion by more than 4 deg (a swing, not sensor noise passed
      through), per second of the window
