"""HPSO tuning of the autopilots (paper Sect. 4): search space, optimizer, results, backends.

* :mod:`tuner.search.space`: the tuned dimensions per controller type and structure (Table A1,
  ``tuner/data/cascade_ranges.yaml``), named by their graph override keys.
* :mod:`tuner.search.hpso`: the paper's HPSO (Eqs. 10-11, Appendix A neighbourhood), ask/tell.
* :mod:`tuner.search.results`: the append-only JSON-lines results file (header, evaluations).
* :mod:`tuner.search.backends`: inline, local process pool and Dask distributed evaluation.
* :mod:`tuner.search.evaluate`: one evaluation (graph run + bag + Eq. 12 fitness, penalties).
* :mod:`tuner.search.tune`: :func:`tune`, the whole loop with resume and its output files.

No module here imports rclpy; graph runs import it inside the launcher when they start.
"""

from __future__ import annotations

from tuner.search.backends import (
    Backend,
    BackendError,
    DaskBackend,
    InlineBackend,
    LocalBackend,
    make_backend,
)
from tuner.search.evaluate import EvaluationOptions, EvaluationTask, evaluate, make_task
from tuner.search.hpso import (
    GenerationRecord,
    Hpso,
    HpsoError,
    HpsoOptions,
    distance_matrix,
    inertia,
    local_best,
    minimize,
    neighbour_mask,
)
from tuner.search.results import (
    EvaluationRecord,
    ResultsError,
    ResultsFile,
    ResultsLog,
    read_results,
)
from tuner.search.space import Dimension, SearchSpace, SearchSpaceError, build_space
from tuner.search.tune import Progress, TuneInterrupted, TuneResult, tune, write_param_file

__all__ = [
    "Backend",
    "BackendError",
    "DaskBackend",
    "Dimension",
    "EvaluationOptions",
    "EvaluationRecord",
    "EvaluationTask",
    "GenerationRecord",
    "Hpso",
    "HpsoError",
    "HpsoOptions",
    "InlineBackend",
    "LocalBackend",
    "Progress",
    "ResultsError",
    "ResultsFile",
    "ResultsLog",
    "SearchSpace",
    "SearchSpaceError",
    "TuneInterrupted",
    "TuneResult",
    "build_space",
    "distance_matrix",
    "evaluate",
    "inertia",
    "local_best",
    "make_backend",
    "make_task",
    "minimize",
    "neighbour_mask",
    "read_results",
    "tune",
    "write_param_file",
]
