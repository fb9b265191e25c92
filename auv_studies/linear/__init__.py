"""Linear analysis of Prestero's REMUS-100 at the cruise trim and of the controllers on it (pure).

By concern:

* :mod:`~auv_studies.linear.cruise`: the plant. :func:`~auv_studies.linear.cruise.cruise_model`
  linearises the 12-state model at the straight-and-level trim; transfer functions, open-loop
  eigenvalues, the anatomy of the right-half-plane zero, the Munk check;
* :mod:`~auv_studies.linear.lti`: LTI helpers (python-control for state space, poles, zeros,
  numerators, ZOH discretisation, frequency responses; the zero-pole-gain record);
* :mod:`~auv_studies.linear.loops`: the planes as sampled plants, closed loops of the direct,
  heading and cascade structures, stability measures and margins at the fin;
* :mod:`~auv_studies.linear.sweeps`: gain sweeps of depth-error-only laws;
* :mod:`~auv_studies.linear.describing`: describing-function limit cycles of the fin saturation.

Controllers. Each core of ``auv_control_node`` is a linear filter of the error followed by a
saturation (for the paper's depth gains the fin clip at 13.8 deg acts long before the fuzzy
universe ends), so its small-signal model is exact inside the unsaturated region. The models are
the registry's (``auv_control_node.registry.linear_terms``), realised as state space by
:func:`auv_control_node.linear.controller_ss`, discretised as the cores run them:

* SIFOFLC: u = r s0 k_d (D^alpha e + lam e) / sqrt(1 + lam^2), s0 = slope of the SIFLC map at
  d_n = 0 (1 for the default breakpoints and singletons); D^alpha the Oustaloup filter discretised
  with the first-order hold exactly as :class:`auv_control_node.oustaloup.OustaloupFilter` does;
* T-S FLC: u = r s0 (k_e e + k_edot e_dot), e_dot the backward difference (in the central region
  |k_e e + k_edot e_dot| <= 1/3 the T-S output equals the SIFLC of the sum exactly);
* FOPID: u = kp e + ki D^-lambda e + kd D^mu e with the same filters.

Closed loops are built in discrete time at the control period h with the plant discretised by a
zero-order hold (the mission's tick order: measure at t_k, command held over [t_k, t_k+1], no
extra delay), so "stable" means spectral radius < 1. Continuous versions (controller = the
continuous Oustaloup filter) show what the paper's continuous (Simulink) design would give.

Sign conventions are those of :mod:`auv_control_node.tracking`: e = ref - measurement; direct depth
delta_s = -u; rudder delta_r = -u; cascade theta_cmd = +u_outer, delta_s = +u_inner. Units: rad,
m, s; frequencies in rad/s. ``python -m auv_studies.stability`` prints the findings
(``docs/stability.md``).
"""
