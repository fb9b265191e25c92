"""Tuning on equal terms: every controller type HPSO-tuned in the cascade, without and with the
structural aids, over several seeds; statistics, rank tests, graph re-runs, the paper's claims.

The study (``python -m auv_studies.tuning`` is its command line), in three modules:
:mod:`~auv_studies.equal_terms.plan` (what is tuned, the tunings, their outcomes and saved bests,
the re-runs), :mod:`~auv_studies.equal_terms.stats` (order statistics and rank tests) and
:mod:`~auv_studies.equal_terms.render` (the tables and the report). In turn:
* **Tunings.** For every controller type (SIFOFLC, FOPID, T-S FLC), every aids setting and every
  seed: :func:`tuner.search.tune.tune` with the paper's HPSO budget (its defaults: 10 particles, 20
  generations, i.e. 210 evaluations) in the cascade structure (heading: Table A1 ranges; the two
  depth stages: ``tuner/data/cascade_ranges.yaml``), ``engine="mission"`` (the plain loop
  :func:`tuner.mission.run_mission`, bit-identical to the graph), one worker (the ``inline``
  backend: the evaluations run in this process). Each tuning is its own results file
  ``<out>/tuning/<type>_cascade_<aids>_seed<n>.jsonl``; an existing file is resumed (a complete one
  is replayed without a single mission), so the study can be stopped and restarted at will.
* **Aids settings.** ``none``: the graph's controller files only (the working cascade sets of
  ``auv_control_node/params/*_cascade.yaml`` give every untuned field; the tuned fields are
  searched). ``aids``: the same plus ``auv_control_node/params/aids.yaml`` loaded after them
  (``plan.write_aids_graph``), for every type alike: the reference feed-forward on (pitch
  ``-asin(z_dot_ref / u)`` and rudder ``0.539 r_ref``, both properties of the vehicle and the
  reference, not gains to tune) and an ordinary integral path (lambda = 1, exact integrator, clamp
  anti-windup) on the heading stage (ki = +0.05) and the cascade's depth stage (ki = -0.05).
  **Choice: the aid gains are fixed from aids.yaml, not searched.** The aid is a structure added
  identically to every law; the searched dimensions stay those of each law (SIFOFLC 6, FOPID 15, T-S
  FLC 3), the same in both aids settings, so the HPSO budget per dimension does not change with the
  aids and a with/without difference is the aid's, not a bigger search's. FOPID keeps its own ki
  (part of its law, searched in both settings, as in the paper); its aid integral adds to it. The
  HPSO tunes every law's gains around the same fixed integral, so the ratio of integral to law
  action is tuned for all three. (Searching the aid gains would need :func:`~tuner.search.tune.tune`
  to take a search space beyond :func:`~tuner.search.space.build_space`'s.)
* **Statistics** over the seeds of each type x aids (``stats.describe``): median, min (the best),
  max, IQR (numpy's linear-interpolation quartiles) of the fitness of each seed's best, and of its
  depth RMS and yaw RMS (last 200 s), peak |pitch| and stern saturation [% of the time], as
  :func:`auv_score.summary.summarize` gives them (the results file's summary of the best
  evaluation). Between the types, per aids setting (``stats.rank_tests``): Kruskal-Wallis across the
  three, and pairwise two-sided Mann-Whitney U (scipy's ``method="auto"``: exact without ties for
  n <= 8). With n = 5 per group the smallest two-sided MWU p is 2 / C(10, 5) = 0.0079
  (``stats.min_mwu_p``): no pair can do better than that, however far apart.
* **Graph re-runs** (``plan.rerun``): the best seed of each type x aids is flown as a recorded graph
  (``auv_launch`` composed mode, bag), scored from the bag with the tuner's scoring
  (:func:`auv_score.bagdata.load_run`, :func:`~auv_score.summary.summarize`), from the saved
  parameter files alone: ``<type>_cascade.yaml`` [+ ``aids.yaml``] + the tuned file (the tuning's
  graph loads every type's working set, but only the active type's sections act).
* **Parameter files** (``plan.save_best``): each type x aids best in the tuner's format
  (:func:`tuner.search.tune.write_param_file`) under ``<out>/params/``, with the load order in its
  header.
* **The paper's claims** (``render.claims_table``, ``render.claim_verdicts``,
  ``render.best_on_fitness``): the Sect. 5 figures (:func:`tuner.report.results_page.claims`) of the
  re-runs of the best SIFOFLC of each aids setting, the paper's Table 3 set and the working set,
  each claim answered yes / no with its number; and whether SIFOFLC is best on fitness.
"""
