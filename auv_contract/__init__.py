"""The graph's contract, shared by every package: what the nodes agree on, and the kit they use.

Pure layer (stdlib, numpy and yaml only; never rclpy):

* :mod:`auv_contract.interface`: topic names, message types, QoS, frames, units, sign conventions;
* :mod:`auv_contract.paramspec`: typed, ranged config dataclasses (``param``, ``check_ranges``);
* :mod:`auv_contract.errors`: :class:`AuvError`, the root of every project error, and
  :class:`ConfigError`, the base of every start-up error;
* :mod:`auv_contract.yamlfile`: the one strict YAML reader (duplicate keys are errors);
* :mod:`auv_contract.frames`, :mod:`auv_contract.convert`, :mod:`auv_contract.cdr`: frame math,
  message conversion and the fast Odometry CDR codec;
* :mod:`auv_contract.stop`: the one :class:`StopRequest` (signals or a caller's event).

ROS layer (rclpy): :mod:`auv_contract.ros` (QoS profiles and message classes, parameter
declaration, the spin/stop runner).
"""

from __future__ import annotations

from auv_contract.errors import AuvError, ConfigError
from auv_contract.stop import StopRequest

__all__ = ["AuvError", "ConfigError", "StopRequest"]
