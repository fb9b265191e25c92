"""Controller registry, parameter files (paper Table 3) and the Table A1 search ranges."""

from __future__ import annotations

import importlib.resources
import math

import pytest
import yaml

from auv_contract.errors import ConfigError
from auv_contract.paramspec import fields_of
from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.paramfile import (
    axis_config,
    flatten,
    load_param_file,
    packaged_param_file,
    validate_params,
)
from auv_control_node.registry import (
    CONTROLLER_TYPES,
    REGISTRY,
    Controller,
    LinearTerm,
    config_class,
    controller_type,
    display_name,
    linear_terms,
    make_controller,
)
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

# Paper Table 3 (controller parameters optimised by HPSO): type, axis, values.
TABLE3 = [
    ("sifoflc", "heading", {"alpha": 1.08, "r": 131.02}),
    ("sifoflc", "depth", {"alpha": 1.21, "r": -102.50}),
    ("fopid", "heading", {"kp": 19.88, "ki": 18.69, "kd": 2.96, "lam": 0.10, "mu": 1.11}),
    ("fopid", "depth", {"kp": -15.50, "ki": 0.0, "kd": -50.0, "lam": 1.5, "mu": 1.12}),
    ("ts_flc", "heading", {"r": 33.20}),
    ("ts_flc", "depth", {"r": -140.43}),
]


def test_types_and_config_classes():
    assert tuple(REGISTRY) == CONTROLLER_TYPES
    assert CONTROLLER_TYPES[:3] == ("sifoflc", "fopid", "ts_flc")  # the paper's three first
    assert [config_class(t) for t in CONTROLLER_TYPES[:3]] == [
        SifoflcConfig,
        FopidConfig,
        TsFlcConfig,
    ]
    # the paper's names (Table 4 column headings), as the results page prints them
    assert [display_name(t) for t in CONTROLLER_TYPES[:3]] == ["SIFOFLC", "FOPID", "T-S FLC"]
    assert all(controller_type(t).name == t for t in CONTROLLER_TYPES)


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_every_type_has_a_linear_model_of_known_branches(type_name):
    terms = linear_terms(type_name, {})
    assert terms and all(isinstance(t, LinearTerm) for t in terms)
    assert {t.kind for t in terms} <= {"gain", "fractional", "difference"}
    cfg = config_class(type_name)()
    assert linear_terms(type_name, cfg) == terms  # a mapping or a config


def test_linear_terms_follow_the_config():
    (frac, gain) = linear_terms("sifoflc", {"alpha": 0.7, "r": 2.0, "lam": 0.5})
    assert (frac.kind, frac.order, gain.kind) == ("fractional", 0.7, "gain")
    assert gain.gain == pytest.approx(0.5 * frac.gain)  # k lam next to k D^alpha
    integ, deriv, kp = linear_terms(
        "fopid", {"kp": 3.0, "ki": 2.0, "lam": 0.4, "integrator": "exact"}
    )
    assert (integ.gain, integ.order, integ.int_order, kp.gain) == (2.0, -0.4, -1, 3.0)
    assert deriv.order == 1.0
    with pytest.raises(ValueError, match="only the direct Oustaloup form"):
        linear_terms("sifoflc", {"oustaloup_form": "split"})
    with pytest.raises(ConfigError, match="unknown controller type 'no_such_type'"):
        linear_terms("no_such_type", {})


@pytest.mark.parametrize(
    ("type_name", "cls"), [("sifoflc", Sifoflc), ("fopid", Fopid), ("ts_flc", TsFlc)]
)
def test_make_controller_satisfies_the_protocol(type_name, cls):
    ctl = make_controller(type_name, {}, 0.01)
    assert isinstance(ctl, cls) and isinstance(ctl, Controller)
    u = ctl.step(0.1)
    assert math.isfinite(u) and ctl.output == u
    ctl.reset()
    assert ctl.output == 0.0 and ctl.rejected == 0
    assert math.isfinite(ctl.prime(0.1, 0.0))
    cfg = config_class(type_name)()
    assert make_controller(type_name, cfg, 0.01).config is cfg


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("no_such_type", {}, 0.01), r"type 'no_such_type'; known: sifoflc, fopid, ts_flc"),
        (("sifoflc", {"alpah": 1.0}, 0.01), r"sifoflc: unknown parameter\(s\) alpah; known: "),
        (("fopid", {"kp": "high"}, 0.01), "kp = 'high': expected a number"),
        (("ts_flc", {"r": 1e9}, 0.01), "r = 1000000000.0 rad is outside"),
        (("sifoflc", [("alpha", 1.0)], 0.01), "must be a mapping"),
        (("sifoflc", {}, 0.0), r"control period = 0.0 s is outside \[0.0001, 1.0\]"),
        (("sifoflc", {}, math.nan), "control period = nan s is outside"),
        (("sifoflc", {}, "fast"), "expected a number of seconds"),
    ],
)
def test_make_controller_errors(args, match):
    with pytest.raises(ConfigError, match=match):
        make_controller(*args)


def test_config_class_unknown():
    with pytest.raises(ConfigError, match="known: sifoflc, fopid, ts_flc"):
        config_class("lqr")


@pytest.mark.parametrize(("type_name", "axis", "values"), TABLE3)
def test_param_files_hold_table3(type_name, axis, values):
    params = load_param_file(packaged_param_file(type_name))
    assert params["controller_type"] == type_name
    assert params[axis] == {type_name: values}
    cfg = axis_config(params, axis)
    assert {k: getattr(cfg, k) for k in values} == values
    assert all(isinstance(v, float) for v in params[axis][type_name].values())  # ROS doubles
    assert isinstance(make_controller(type_name, params[axis][type_name], 0.01), Controller)


def test_param_file_headers_cite_table3():
    for type_name in CONTROLLER_TYPES:  # every type ships a file with a header comment
        text = packaged_param_file(type_name).read_text(encoding="utf-8")
        assert text.startswith("#")
        if type_name in {t for t, _, _ in TABLE3}:  # the paper's types cite their table
            assert "Table 3" in text.split("/**:")[0]


def test_flatten_gives_ros_dotted_names():
    params = load_param_file(packaged_param_file("sifoflc"))
    assert flatten(params) == {
        "controller_type": "sifoflc",
        "heading.sifoflc.alpha": 1.08,
        "heading.sifoflc.r": 131.02,
        "depth.sifoflc.alpha": 1.21,
        "depth.sifoflc.r": -102.50,
    }


BAD_FILES = [
    ("/**: [unclosed\n", "malformed YAML"),
    ("- 1\n- 2\n", "expected exactly one node entry"),
    ("/**:\n  parameters: {}\n", "has no 'ros__parameters:' mapping"),
    ("/**:\n  ros__parameters:\n    controller_type: no_such_type\n    heading: {}\n",
     "controller_type = 'no_such_type'"),
    ("/**:\n  ros__parameters:\n    controller_type: fopid\n", "no stage section"),
    ("/**:\n  ros__parameters:\n    controller_type: fopid\n    roll: {fopid: {kp: 1.0}}\n",
     "unknown section 'roll'"),
    ("/**:\n  ros__parameters:\n    controller_type: fopid\n    depth: {fopid: 3.0}\n",
     "depth.fopid: expected a mapping"),
    ("/**:\n  ros__parameters:\n    controller_type: fopid\n    depth: {no_such_type: {kp: 1.0}}\n",
     "depth: unknown controller type 'no_such_type'"),
    ("/**:\n  ros__parameters:\n    controller_type: fopid\n    depth: {fopid: {ki: 0}}\n",
     r"depth.fopid.ki = 0: write 0.0 \(ROS double\)"),
    ("/**:\n  ros__parameters:\n    controller_type: sifoflc\n"
     "    heading: {sifoflc: {alpha: 3.0}}\n",
     r"heading.sifoflc: alpha = 3.0 is outside"),
    ("/**:\n  ros__parameters:\n    controller_type: ts_flc\n    depth: {ts_flc: {gain: 1.0}}\n",
     r"depth.ts_flc: unknown parameter\(s\) gain"),
    ("/**:\n  ros__parameters:\n    controller_type: ts_flc\n    gain: 1.0\n",
     "unknown setting 'gain'"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "match"), BAD_FILES)
def test_malformed_param_files(tmp_path, text, match):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match) as info:
        load_param_file(path)
    assert str(path) in str(info.value)


def test_an_overlay_of_run_settings_alone_loads(tmp_path):
    path = tmp_path / "filters.yaml"
    text = "/**:\n  ros__parameters:\n    depth_filter_tau: 1.0\n    yaw_filter_tau: 0.3\n"
    path.write_text(text, encoding="utf-8")
    assert load_param_file(path) == {"depth_filter_tau": 1.0, "yaw_filter_tau": 0.3}


def test_missing_param_file(tmp_path):
    with pytest.raises(ConfigError, match=r"missing\.yaml: cannot read parameter file"):
        load_param_file(str(tmp_path / "missing.yaml"))


def test_axis_config_errors():
    params = validate_params({"controller_type": "ts_flc", "heading": {"ts_flc": {"r": 1.0}}})
    with pytest.raises(ConfigError, match=r"depth.ts_flc is not in the parameters; available: hea"):
        axis_config(params, "depth")


def _table_a1() -> dict:
    text = (importlib.resources.files("tuner") / "data" / "table_a1_ranges.yaml").read_text()
    return yaml.safe_load(text)


def test_table_a1_ranges_cover_table3_and_name_config_fields():
    doc = _table_a1()
    assert "Table A1" in doc["source"]
    assert set(doc) - {"source", "note"} == {t for t, _, _ in TABLE3}  # the paper's types
    for type_name, axis, values in TABLE3:
        ranges = doc[type_name][axis]
        assert set(ranges) == set(values)
        assert set(ranges) <= {info.name for info in fields_of(config_class(type_name))}
        for key, (lo, hi) in ranges.items():
            assert lo < hi and lo <= values[key] <= hi, (type_name, axis, key)
            config_class(type_name)(**{key: lo})  # the ranges are valid config values
            config_class(type_name)(**{key: hi})
