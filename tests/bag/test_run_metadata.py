"""The recorder's run_metadata parameter: a JSON object of strings, or nothing."""

from __future__ import annotations

import pytest

from auv_bag.recorder_config import RecorderConfig, parse_run_metadata
from auv_contract.errors import ConfigError


def test_run_metadata_is_a_json_object_of_strings():
    assert parse_run_metadata("") == {}
    assert parse_run_metadata('{"scenario": "noise"}') == {"scenario": "noise"}
    for bad in ("{", '["noise"]', '{"seed": 3}'):
        with pytest.raises(ConfigError, match="run_metadata"):
            RecorderConfig(output="x.mcap", run_metadata=bad)
