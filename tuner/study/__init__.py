"""Stability study of the paper's controllers on Prestero's REMUS-100 model (no rclpy).

* :mod:`tuner.study.linear`: linearisation at the cruise trim, transfer functions, open-loop
  eigenvalues, linear models of the controller cores (discretised as the cores run them), closed
  loops, gain sweeps and describing-function predictions.
* :mod:`tuner.study.closed_loop`: nonlinear closed-loop missions (:func:`tuner.mission.run_mission`)
  and their metrics for the paper's Table 3 sets and for the working sets.
* :mod:`tuner.study.sensors`: the same missions on measured odometry (noise, bias, quantization,
  latency: :mod:`auv_sim_node.sensors`), scored on the truth (``bench/study_sensors.py``).
* :mod:`tuner.study.equal_terms`: every type HPSO-tuned in the cascade without and with the
  structural aids over several seeds: statistics, rank tests, graph re-runs, the paper's claims
  (``bench/study_tuning.py``).

See ``docs/stability.md`` for the findings and ``bench/study_stability.py`` /
``bench/study_control_rate.py`` for the commands that print them.
"""

from __future__ import annotations
