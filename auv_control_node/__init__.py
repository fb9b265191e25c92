"""Pure-numeric controller cores of the REMUS-100 spiral-dive autopilot (no rclpy).

SIFOFLC (paper Sect. 3), two-input T-S FLC (Table 1) and FOPID, all on the FOTF Oustaloup
operator (paper Eq. 8) with an exact first-order-hold discretisation. The ROS node lives in
``auv_control_node.ros.node`` and is not imported here. Build cores with :func:`make_controller`.
"""

from __future__ import annotations

from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.fuzzy import Partition, siflc, smf, toeplitz_table, trimf, ts_infer, zmf
from auv_control_node.oustaloup import (
    OustaloupFilter,
    OustaloupParams,
    oustaloup_response,
    oustaloup_zpk,
)
from auv_control_node.paramfile import load_param_file, packaged_param_file
from auv_control_node.registry import (
    CONTROLLER_TYPES,
    Controller,
    config_class,
    make_config,
    make_controller,
)
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

__all__ = [
    "CONTROLLER_TYPES",
    "Controller",
    "Fopid",
    "FopidConfig",
    "OustaloupFilter",
    "OustaloupParams",
    "Partition",
    "Sifoflc",
    "SifoflcConfig",
    "TsFlc",
    "TsFlcConfig",
    "config_class",
    "load_param_file",
    "make_config",
    "make_controller",
    "oustaloup_response",
    "oustaloup_zpk",
    "packaged_param_file",
    "siflc",
    "smf",
    "toeplitz_table",
    "trimf",
    "ts_infer",
    "zmf",
]
