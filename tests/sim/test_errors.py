"""The simulator package's errors: one root, each keeping the builtin base its callers catch."""

from __future__ import annotations

import inspect

import pytest

from auv_contract.errors import ConfigError
from auv_sim_node import errors
from auv_sim_node.errors import SimError, TrimError, VehicleFileError
from auv_sim_node.vehicle import load_vehicle


def test_every_error_of_the_package_is_a_sim_error():
    classes = [
        c for _, c in inspect.getmembers(errors, inspect.isclass) if c.__module__ == errors.__name__
    ]
    assert sorted(c.__name__ for c in classes) == ["SimError", "TrimError", "VehicleFileError"]
    assert all(issubclass(c, SimError) for c in classes)


@pytest.mark.parametrize(
    ("error", "builtin"), [(VehicleFileError, ConfigError), (TrimError, RuntimeError)]
)
def test_each_error_keeps_its_builtin_base(error: type[Exception], builtin: type[Exception]):
    assert error.__mro__[1] is SimError and issubclass(error, builtin)


def test_a_bad_vehicle_file_is_caught_by_either_base(tmp_path):
    for base in (SimError, ConfigError, ValueError):
        with pytest.raises(base, match="no such vehicle file"):
            load_vehicle(tmp_path / "nope.yaml")
