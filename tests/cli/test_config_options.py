"""Command-line options generated from a config class (``auv_contract.nodecli``): one option per
field, its help from the field metadata, the config built with the class's own checks."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from auv_contract.errors import ConfigError
from auv_contract.nodecli import ArgumentParser, add_config_options, config_from_options
from auv_contract.paramspec import check_ranges, param


@dataclass(frozen=True, kw_only=True)
class Knobs:
    """Every kind of field a config class can have."""

    gain: float = param(1.5, "Loop gain (1.0 = +-100 %)", unit="rad/m", lo=0.0, hi=10.0)
    steps: int = param(3, "Number of steps", lo=1)
    mode: str = param("fast", "How to step", choices=("fast", "exact"))
    table_file: str = param("", "Table to read; empty = none")
    label: str = param("run", "Name in the output")
    verbose: bool = param(False, "Say more")
    weights: tuple[float, ...] = param((1.0, 2.0), "Term weights", lo=0.0, length=2)

    def __post_init__(self) -> None:
        check_ranges(self)


def _parser() -> ArgumentParser:
    parser = ArgumentParser(prog="knobs")
    parser.add_argument("--json", action="store_true")
    add_config_options(parser, Knobs, title="knobs (Knobs)", description="All of them.")
    return parser


def _config(*argv: str) -> Knobs:
    return config_from_options(Knobs, _parser().parse_args(list(argv)))


def test_no_option_given_is_the_class_defaults():
    assert _config() == Knobs()
    assert _config("--json") == Knobs()


def test_every_kind_of_field_is_parsed_into_the_config():
    cfg = _config(
        "--gain", "2", "--steps", "4", "--mode", "exact", "--table-file", "t.yaml",
        "--label", "x y", "--verbose", "--weights", "0.5", "3",
    )  # fmt: skip
    assert cfg == Knobs(
        gain=2.0, steps=4, mode="exact", table_file="t.yaml", label="x y", verbose=True,
        weights=(0.5, 3.0),
    )  # fmt: skip
    assert isinstance(cfg.gain, float) and isinstance(cfg.weights, tuple)
    assert _config("--no-verbose").verbose is False


def test_help_names_each_option_with_the_node_help_words():
    text = " ".join(_parser().format_help().split())
    for entry in (
        "--gain X Loop gain (1.0 = +-100 %) [rad/m]; range [0.0, 10.0]; default 1.5",
        "--steps N Number of steps; range [1, inf]; default 3",
        "--mode {fast,exact} How to step; one of: fast | exact; default 'fast'",
        "--table-file FILE Table to read; empty = none; default ''",
        "--label TEXT Name in the output; default 'run'",
        "--verbose, --no-verbose Say more; default false",
        "--weights X X Term weights; range [0.0, inf]; 2 values; default [1.0, 2.0]",
    ):
        assert entry in text, entry
    assert "knobs (Knobs): All of them." in text


def test_values_out_of_range_are_the_class_errors():
    with pytest.raises(ConfigError, match=r"gain = 11\.0 rad/m is outside \[0\.0, 10\.0\]"):
        _config("--gain", "11")
    with pytest.raises(ConfigError, match=r"weights = -1\.0 is outside"):
        _config("--weights", "-1", "1")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--steps", "2.5"], "argument --steps: invalid int value: '2.5'"),
        (["--gain", "no_such_number"], "argument --gain: invalid float value: 'no_such_number'"),
        (["--mode", "no_such_mode"], "argument --mode: invalid choice: 'no_such_mode'"),
        (["--weights", "1"], "argument --weights: expected 2 arguments"),
    ],
)
def test_malformed_values_are_one_usage_error(capsys, argv, message):
    with pytest.raises(SystemExit) as info:
        _parser().parse_args(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {message}") and err.endswith("(see knobs --help)\n"), err
