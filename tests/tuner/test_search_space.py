"""The HPSO search space (search.space): Table A1 and cascade ranges as override-keyed dims."""

from __future__ import annotations

import importlib.resources
import itertools

import numpy as np
import pytest
import yaml

from auv_control_node.axis import AxisConfig
from auv_control_node.paramfile import load_param_file, validate_params
from auv_control_node.registry import CONTROLLER_TYPES, make_config
from tuner.mission import AxisSetup, MissionSpec, run_mission
from tuner.search import space as space_module
from tuner.search.space import (
    CASCADE_FILE,
    PROJECT_FILE,
    TABLE_A1_FILE,
    SearchSpaceError,
    build_space,
    dimensions_from,
    load_ranges,
    range_file,
)

H, D = "heading_controller", "depth_controller"

PAPER_TYPES = ("sifoflc", "fopid", "ts_flc")
"""The three control systems of the paper's Table A1 (SIFOFLC, FOPID, T-S FLC)."""

# Paper Appendix A, Table A1 (Searching range of parameters), one row per parameter and axis.
TABLE_A1 = [
    ("sifoflc", f"{H}.heading.sifoflc.alpha", 0.1, 1.5),
    ("sifoflc", f"{H}.heading.sifoflc.r", 5.0, 150.0),
    ("sifoflc", f"{D}.depth.sifoflc.alpha", 0.1, 1.5),
    ("sifoflc", f"{D}.depth.sifoflc.r", -150.0, -5.0),
    ("fopid", f"{H}.heading.fopid.kp", 0.0, 20.0),
    ("fopid", f"{H}.heading.fopid.ki", 0.0, 20.0),
    ("fopid", f"{H}.heading.fopid.kd", 0.0, 10.0),
    ("fopid", f"{H}.heading.fopid.lam", 0.1, 1.5),
    ("fopid", f"{H}.heading.fopid.mu", 0.1, 1.5),
    ("fopid", f"{D}.depth.fopid.kp", -20.0, 0.0),
    ("fopid", f"{D}.depth.fopid.ki", -20.0, 0.0),
    ("fopid", f"{D}.depth.fopid.kd", -50.0, 0.0),
    ("fopid", f"{D}.depth.fopid.lam", 0.1, 1.5),
    ("fopid", f"{D}.depth.fopid.mu", 0.1, 1.5),
    ("ts_flc", f"{H}.heading.ts_flc.r", 0.0, 150.0),
    ("ts_flc", f"{D}.depth.ts_flc.r", -150.0, 0.0),
]
SIZES = [  # paper Sect. 4.2: SIFOFLC 4, FOPID 10, T-S FLC 2 (direct); cascade: + one depth stage
    ("sifoflc", "direct", 4),
    ("fopid", "direct", 10),
    ("ts_flc", "direct", 2),
    ("sifoflc", "cascade", 6),
    ("fopid", "cascade", 15),
    ("ts_flc", "cascade", 3),
]
ALL = [(t, s) for t, s, _ in SIZES]


@pytest.mark.parametrize(("type_name", "name", "lo", "hi"), TABLE_A1, ids=[r[1] for r in TABLE_A1])
def test_direct_ranges_are_table_a1(type_name: str, name: str, lo: float, hi: float):
    dims = {d.name: d for d in build_space(type_name).dimensions}
    assert (dims[name].lo, dims[name].hi) == (lo, hi)
    assert dims[name].source == "table_a1_ranges.yaml"


@pytest.mark.parametrize(("type_name", "structure", "size"), SIZES)
def test_dimension_counts(type_name: str, structure: str, size: int):
    space = build_space(type_name, structure=structure)
    assert len(space) == size == space.lower.size == space.upper.size
    assert np.all(space.lower < space.upper)
    assert space.names == tuple(d.name for d in space.dimensions)


def test_direct_order_is_heading_then_depth_in_file_order():
    assert build_space("sifoflc").names == tuple(r[1] for r in TABLE_A1[:4])


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_cascade_keeps_the_heading_range_and_adds_both_depth_stages(type_name: str):
    direct, cascade = build_space(type_name), build_space(type_name, structure="cascade")
    heading = [d for d in direct.dimensions if d.stage == "heading"]
    assert [d for d in cascade.dimensions if d.stage == "heading"] == heading
    stages = [d.stage for d in cascade.dimensions if d.node == D]
    assert stages == sorted(stages, key=["cascade_depth", "cascade_pitch"].index)
    assert set(stages) == {"cascade_depth", "cascade_pitch"}
    sources = {d.source for d in cascade.dimensions if d.node == D}
    assert sources == {range_file(type_name, "cascade_depth")}


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_cascade_stages_use_the_depth_sign_pattern(type_name: str):
    for d in build_space(type_name, structure="cascade").dimensions:
        if d.node == D and d.field in ("r", "kp", "ki", "kd"):
            assert d.hi <= 0.0, d.name
        if d.field in ("alpha", "lam", "mu"):
            assert (d.lo, d.hi) == (0.1, 1.5), d.name


def test_cascade_file_cites_its_source_and_covers_the_papers_types():
    ranges = load_ranges(CASCADE_FILE)
    assert set(ranges) == set(PAPER_TYPES)
    assert all(set(v) == {"cascade_depth", "cascade_pitch"} for v in ranges.values())


def test_the_table_a1_transcription_lists_the_papers_types_only():
    assert set(load_ranges(TABLE_A1_FILE)) == set(PAPER_TYPES)


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_every_type_has_its_ranges_in_the_papers_files_or_the_projects(type_name: str):
    paper, project = load_ranges(TABLE_A1_FILE), load_ranges(PROJECT_FILE)
    assert (type_name in paper) != (type_name in project)
    stages = ("heading", "depth", "cascade_depth", "cascade_pitch")
    expected = (
        [PROJECT_FILE] * 4 if type_name in project else [TABLE_A1_FILE] * 2 + [CASCADE_FILE] * 2
    )
    assert [range_file(type_name, s) for s in stages] == expected


def test_the_project_file_cites_its_source_and_names_no_paper_type():
    assert not set(load_ranges(PROJECT_FILE)) & set(PAPER_TYPES)


def test_a_paper_type_in_the_project_file_is_refused(monkeypatch):
    real = load_ranges

    def ranges(file_name: str) -> dict:
        extra = {"fopid": {"heading": {"kp": [0.0, 1.0]}}} if file_name == PROJECT_FILE else {}
        return {**real(file_name), **extra}

    monkeypatch.setattr(space_module, "load_ranges", ranges)
    with pytest.raises(SearchSpaceError, match=r"project_ranges\.yaml: 'fopid' is a paper type"):
        build_space("fopid")


def test_fixed_overrides_select_the_type_on_both_nodes_and_the_structure():
    space = build_space("fopid", structure="cascade")
    assert dict(space.fixed) == {
        f"{H}.controller_type": "fopid",
        f"{D}.controller_type": "fopid",
        f"{D}.structure": "cascade",
    }
    x = (space.lower + space.upper) / 2
    overrides = space.overrides(x)
    assert overrides[f"{D}.cascade_pitch.fopid.kd"] == -5.0
    assert all(type(overrides[n]) is float for n in space.names)


@pytest.mark.parametrize(("type_name", "structure"), ALL)
def test_every_corner_builds_valid_controllers_and_parameter_files(type_name: str, structure: str):
    space = build_space(type_name, structure=structure)
    corners = [space.lower, space.upper, (space.lower + space.upper) / 2]
    for x in corners:
        params = validate_params(space.ros_parameters(x), source="test")
        assert params["controller_type"] == type_name
        assert params["structure"] == structure  # stated for both: loads over any file
        for stage in {d.stage for d in space.dimensions}:
            make_config(type_name, params[stage][type_name])
        text = yaml.safe_dump({"/**": {"ros__parameters": params}})
        assert yaml.safe_load(text)["/**"]["ros__parameters"] == params


def test_ros_parameters_layout_matches_the_packaged_files():
    space = build_space("sifoflc")
    params = space.ros_parameters([1.08, 131.02, 1.21, -102.5])
    assert params == {
        "controller_type": "sifoflc",
        "structure": "direct",
        "heading": {"sifoflc": {"alpha": 1.08, "r": 131.02}},
        "depth": {"sifoflc": {"alpha": 1.21, "r": -102.5}},
    }


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_the_working_cascade_sets_lie_inside_the_box(type_name: str):
    ref = importlib.resources.files("auv_control_node") / "params" / f"{type_name}_cascade.yaml"
    if not ref.is_file():
        pytest.skip(f"no {type_name}_cascade.yaml working set")
    params = load_param_file(ref)
    space = build_space(type_name, structure="cascade")
    for d in space.dimensions:
        value = params[d.stage][type_name].get(d.field)
        if value is not None:
            assert d.lo <= value <= d.hi, f"{d.name} = {value} outside [{d.lo}, {d.hi}]"


def test_the_cascade_box_corners_fly_the_spiral_briefly():
    # Outer/inner extremes of the SIFOFLC cascade box, 30 s of the mission: no divergence.
    space = build_space("sifoflc", structure="cascade")
    depth = [d for d in space.dimensions if d.node == D]
    for ro, ri in itertools.product(*((d.lo, d.hi) for d in depth if d.field == "r")):
        params = {"cascade_depth": {"sifoflc": {"r": ro}}, "cascade_pitch": {"sifoflc": {"r": ri}}}
        spec = MissionSpec(
            depth=AxisSetup(AxisConfig(structure="cascade"), params),
            heading=AxisSetup(params={"heading": {"sifoflc": {"alpha": 1.08, "r": 131.02}}}),
            end_time=30.0,
        )
        rec = run_mission(spec)
        assert not rec.diverged and np.all(np.isfinite(rec.state))


# -- errors ---------------------------------------------------------------------------------------
def test_unknown_type_and_structure_are_refused():
    with pytest.raises(SearchSpaceError, match="type 'no_such_type'; expected one of: sifoflc"):
        build_space("no_such_type")
    with pytest.raises(SearchSpaceError, match="structure 'parallel'; expected one of: direct"):
        build_space("sifoflc", structure="parallel")


@pytest.mark.parametrize(
    ("section", "match"),
    [
        ({}, r"x.yaml: sifoflc.heading: missing"),
        ({"gain": [0.0, 1.0]}, r"x.yaml: sifoflc.heading.gain: not a float field"),
        ({"end_sets": [0.0, 1.0]}, r"end_sets: not a float field"),
        ({"alpha": [1.5, 0.1]}, r"alpha = \[1.5, 0.1\]: expected finite lo < hi"),
        ({"alpha": [0.1]}, r"alpha = \[0.1\]: expected \[lo, hi\]"),
        ({"alpha": ["a", 1.0]}, r"expected \[lo, hi\]"),
        ({"alpha": [0.1, 2.5]}, r"alpha = \[0.1, 2.5\] exceeds the config limits \[0.0, 1.99\]"),
    ],
)
def test_bad_range_sections_name_file_and_key(section: dict, match: str):
    with pytest.raises(SearchSpaceError, match=match):
        dimensions_from({"sifoflc": {"heading": section}}, "x.yaml", "sifoflc", "heading", H)


def test_a_missing_range_file_is_an_error():
    with pytest.raises(SearchSpaceError, match=r"nope\.yaml: cannot read range file"):
        load_ranges("nope.yaml")


def test_a_position_of_the_wrong_length_is_refused():
    with pytest.raises(SearchSpaceError, match="position has 3 values, the space has 4"):
        build_space("sifoflc").values([1.0, 2.0, 3.0])
