import copy

import pytest
import yaml

from rmini_drake.errors import RminiUserError
from rmini_drake.paths import ROBOT_DESCRIPTION_YAML
from rmini_drake.robot_description import load_robot_description, parse_robot_description


@pytest.fixture
def raw():
    return yaml.safe_load(ROBOT_DESCRIPTION_YAML.read_text())


def test_dh_table_is_the_settled_reading(description):
    import math
    assert [r.a for r in description.dh] == [0, 0, -0.373, -0.08, 0, 0]
    assert [round(math.degrees(r.alpha)) for r in description.dh] == [0, -90, 0, -90, -90, -90]
    assert [r.d for r in description.dh] == [0.196, 0, 0, 0.391, 0, 0]
    assert description.tool_frame == "r_mini_tool"


def test_every_joint_has_positive_velocity_acceleration_and_effort_limits(description):
    assert (description.velocity_limits > 0).all()
    assert (description.acceleration_limits > 0).all()
    assert (description.effort_limits > 0).all()
    assert (description.lower_limits < description.upper_limits).all()


def test_unknown_key_is_named(raw):
    raw["joints"]["joint2"]["velocty"] = 1.0
    with pytest.raises(RminiUserError, match=r"joints\.joint2\.velocty: unknown key"):
        parse_robot_description(raw, "r_mini.yaml")


def test_negative_mass_is_rejected_with_its_key(raw):
    raw["links"]["r_mini_link3"]["mass"] = -0.6
    with pytest.raises(RminiUserError, match=r"r_mini.yaml: links\.r_mini_link3\.mass: must be positive"):
        parse_robot_description(raw, "r_mini.yaml")


def test_inverted_joint_limits_are_rejected(raw):
    bad = copy.deepcopy(raw)
    bad["joints"]["joint1"]["lower"] = 4.0
    with pytest.raises(RminiUserError, match="joints.joint1: lower limit must be below upper"):
        parse_robot_description(bad, "x.yaml")


def test_nan_dimension_is_rejected(raw):
    raw["links"]["r_mini_link2"]["shapes"][0]["cylinder"]["radius"] = float("nan")
    with pytest.raises(RminiUserError, match="radius: must be finite"):
        parse_robot_description(raw, "x.yaml")


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(RminiUserError, match="robot description file not found"):
        load_robot_description(tmp_path / "nope.yaml")
