"""User fields named from YAML (``fields.<name>.type: module:Class``) and the field registry.

A user field changes the plan as its physics says (a floor the hand does not go through), sits
after the built-in fields in the composer, and every way of naming it wrongly is one line naming
``fields.<name>`` and exit 2, as the built-in fields' errors are.
"""

import importlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import one_error_line
from user_fields import Floor

import pmp_pin as pp
from pmp_pin.cli import main
from pmp_pin.config import from_dict
from pmp_pin.fields.registry import BUILTIN, build_order, default
from pmp_pin.scenario import build_scenario

ROOT = Path(__file__).resolve().parents[1]
PLANAR = {
    "urdf": str(ROOT / "urdf" / "planar7.urdf"),
    "end_effector": "hand_tip",
    "task_axes": ["y", "z"],
    "posture": {"ankle": 84, "knee": 15, "hip": -5, "lumbar": -5, "shoulder": -110, "elbow": 80},
}
DROP = 0.12
"""[m] the reach goes this far down (and as far forward)."""


def reach(**fields) -> dict:
    return {
        "name": "floor",
        "robot": PLANAR,
        "support": {"com_interval": [-0.05, 0.25], "com_frame": "pelvis_center"},
        "task": {"offset": [DROP, -DROP], "duration": 0.4, "settle": 0.2},
        "fields": fields,
    }


def hand_z(config: dict) -> tuple[np.ndarray, pp.Trajectory]:
    result = pp.run(from_dict(config))
    traj = result.trajectory
    return traj.p_ee[:, 1], traj


def test_a_user_field_from_yaml_holds_the_hand_above_its_floor():
    free, _ = hand_z(reach())
    floor = free[0] - DROP / 2
    assert free.min() < floor - 0.05  # without the floor the hand goes well below it
    held, traj = hand_z(reach(my_floor={"type": "user_fields:Floor", "height": float(floor)}))
    # At rest the floor's spring (2e4 N/m) holds the focal pull, saturated at 100 N straight down
    # (the target is 60 mm below the floor, 120 N of a 2000 N/m spring): 5 mm deep.
    assert floor - held[-1] == pytest.approx(100 / 2.0e4, rel=0.01)
    assert floor - held.min() < 1.01 * 100 / 2.0e4
    assert "my_floor" in traj.field_torques


def test_user_fields_come_after_the_built_in_ones_named_by_their_key():
    scenario = build_scenario(
        from_dict(reach(my_floor={"type": "user_fields:Floor", "height": 0.5, "stiffness": 10}))
    )
    names = [f.name for f in scenario.composer.fields]
    assert names == ["focal", "rom", "com", "my_floor"]
    user = scenario.composer.fields[-1]
    assert isinstance(user, Floor) and user.height == 0.5 and user.stiffness == 10
    assert scenario.focal is scenario.composer.fields[0]
    assert scenario.support is scenario.composer.fields[2].support


def test_the_resolved_config_keeps_the_user_field():
    config = from_dict(reach(my_floor={"type": "user_fields:Floor", "height": 0.5}))
    again = from_dict(yaml.safe_load(config.dump()))
    assert again.spec.fields.user_fields()["my_floor"].params == {"height": 0.5}
    assert again.resolved()["fields"]["my_floor"] == {"type": "user_fields:Floor", "height": 0.5}


def test_the_registry_gives_the_fields_defaults_once():
    from pmp_pin.fields import ComField, FocalField, FootAnchorField, RomField
    from pmp_pin.fields.feet import DEFAULT_ROTATIONAL_STIFFNESS, DEFAULT_STIFFNESS

    spec = from_dict(reach()).spec.fields
    assert spec.focal.stiffness == default(BUILTIN["focal"].spec, "stiffness") == 2000.0
    assert spec.feet.stiffness == DEFAULT_STIFFNESS == 3.0e5
    assert spec.feet.rotational_stiffness == DEFAULT_ROTATIONAL_STIFFNESS == 3.0e4
    import inspect

    for cls, key, arg in (
        (FocalField, "focal", "max_force"),
        (ComField, "com", "gain"),
        (RomField, "rom", "sharpness"),
        (FootAnchorField, "feet", "rotational_stiffness"),
    ):
        want = getattr(getattr(spec, key), arg)
        assert inspect.signature(cls).parameters[arg].default == want
    for entry in BUILTIN.values():  # each builder is found where its entry says
        module, name = entry.builder.split(":")
        assert callable(getattr(importlib.import_module(module), name)), entry.builder
    assert [e.key for e in build_order()] == [
        "focal",
        "rom",
        "com",
        "feet",
        "self_collision",
        "obstacles",
    ]


def write(tmp_path: Path, fields: dict) -> Path:
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(reach(**fields), sort_keys=False))
    return path


@pytest.mark.parametrize(
    ("entry", "key", "fragment"),
    [
        ({"type": "no_such_module_zz:Wall"}, "fields.my_wall.type", "cannot import module"),
        ({"type": "user_fields:Flor"}, "fields.my_wall.type", "did you mean 'Floor'"),
        ({"type": "user_fields:NOT_A_FIELD"}, "fields.my_wall.type", "not a pmp_pin.Field"),
        ({"type": "pmp_pin.robot:Robot"}, "fields.my_wall.type", "not a pmp_pin.Field"),
        ({"type": "user_fields"}, "fields.my_wall.type", "must be 'module:Class'"),
        ({"type": 3}, "fields.my_wall.type", "must be a string"),
        ({"type": "user_fields:Floor"}, "fields.my_wall", "missing 1 required keyword"),
        ({"type": "user_fields:Floor", "height": 0, "hieght": 1}, "fields.my_wall", "'hieght'"),
        ({"type": "user_fields:Floor", "height": 0, "stiffness": -1}, "fields.my_wall", "> 0"),
        ({"type": "user_fields:Broken"}, "fields.my_wall", "cannot be built"),
        ({"height": 0.3}, "fields.my_wall", "unknown key 'my_wall'"),
    ],
)
@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_bad_user_field_is_one_line_naming_it(
    entry, key, fragment, command, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    path = write(tmp_path, {"my_wall": entry})
    args = [command, str(path)] + (
        ["--out", str(tmp_path / "out"), "--quiet"] if command == "run" else []
    )
    assert main(args) == 2
    line = one_error_line(capsys)
    prefix = f"pmp-pin: error: {path}: {key}: "
    assert line.startswith(prefix), line
    assert fragment in line, line
    assert not (tmp_path / "out").exists()


def test_a_built_in_key_keeps_its_meaning(tmp_path, capsys):
    path = write(tmp_path, {"focal": {"type": "user_fields:Floor", "height": 0}})
    assert main(["validate", str(path)]) == 2
    assert "fields.focal.type: unknown key 'type'" in one_error_line(capsys)


def test_an_unknown_field_key_suggests_the_close_name(tmp_path, capsys):
    path = write(tmp_path, {"foca": {"stiffness": 100}})
    assert main(["validate", str(path)]) == 2
    line = one_error_line(capsys)
    assert "fields.foca: unknown key 'foca' (did you mean 'focal'?)" in line
