"""The studies beyond the paper: stability, control rate, aids, tuning, sensors, swaps (no rclpy).

Not part of the product: the product packages (``auv_*``, ``guidance_node``, ``tuner``) never
import this one, and it may import all of them (``tests/test_layering.py``). Installed with the
project; its linear analysis needs the optional extra ``studies`` (python-control). Every study
is a module run from the repository root as ``python -m auv_studies.<name>`` (``--help`` for its
options); its default output files are relative to the current directory:

* :mod:`auv_studies.stability`: the linear analysis at the cruise trim and the 20 Hz mission
  table (``docs/stability.md``, ``docs/stability_output/study_stability.txt``);
* :mod:`auv_studies.control_rate`: every set at several control rates and plant variants;
* :mod:`auv_studies.aids`: the structural aids on every type's working set;
* :mod:`auv_studies.tuning`: tuning on equal terms (every type, with and without the aids);
* :mod:`auv_studies.sensors`: noisy, biased and late odometry, and tuning under noise;
* :mod:`auv_studies.realtime`: the graph in lockstep and in real time, side by side;
* :mod:`auv_studies.robustness`: currents and coefficient uncertainty (:mod:`tuner.robustness`);
* :mod:`auv_studies.swaps`: every ordered pair of types swapped mid-dive.

Their building blocks:

* :mod:`auv_studies.linear`: the linear models of the plant and of the controllers on it;
* :mod:`auv_studies.missions`: nonlinear closed-loop missions of named controller sets and
  their metrics;
* :mod:`auv_studies.sensor_runs`: the same missions on measured odometry, scored on the truth;
* :mod:`auv_studies.equal_terms`: the tuning study's plan, statistics and report;
* :mod:`auv_studies.feedforward`: the steady spiral and the feed-forward gain of the aids.

``python -m auv_studies`` (:mod:`auv_studies.report`) writes the studies page ``docs/studies.md``
from the output files and reruns chosen studies first.
"""

from __future__ import annotations
