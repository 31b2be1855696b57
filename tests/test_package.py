"""The package as a newcomer meets it: public names, the README's snippets, the shipped body."""

import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

import pmp_pin as pp
from pmp_pin.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_public_names_are_the_documented_list_and_all_resolve():
    assert set(pp.__all__) == {*pp._PUBLIC, "__version__"}
    for name in pp.__all__:
        assert getattr(pp, name) is not None, name
    assert isinstance(pp.OrientationField, type) and callable(pp.torque_profile)
    assert pp.SceneData is pp.viewer.SceneData


def test_a_submodule_of_the_same_name_does_not_hide_the_function():
    import pmp_pin.simulate  # noqa: F401 - sets the package attribute, as the engine does

    assert isinstance(pp.simulate, types.FunctionType)
    assert pp.simulate is sys.modules["pmp_pin.simulate"].simulate


def test_every_name_the_readme_uses_exists():
    names = set(re.findall(r"\b(?:pp|pmp_pin)((?:\.[A-Za-z_]\w*)+)", README))
    assert names, "the README uses pmp_pin names"
    for dotted in names:
        obj = pp
        for part in dotted.strip(".").split("."):
            if part in ("py", "md", "yaml"):  # a file name, not an attribute
                break
            obj = getattr(obj, part)


def test_the_readme_python_snippet_runs_from_any_folder(tmp_path):
    snippet = README.split("## Python API", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    assert "urdf/" not in snippet  # no path relative to the repository
    result = subprocess.run(
        [sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert float(result.stdout.split()[-1]) < 1e-3  # the final error [m]: the reach arrives


def test_the_packaged_planar_body_is_the_repository_file():
    packaged = Path(pp.robot_loaders.PLANAR7_URDF)
    assert packaged.is_file() and packaged.parent.parent == Path(pp.__file__).parent
    assert packaged.read_bytes() == (ROOT / "urdf" / "planar7.urdf").read_bytes()
    robot = pp.Robot.planar7(posture={"elbow": 60})
    reference = pp.Robot.from_urdf(ROOT / "urdf" / "planar7.urdf", "hand_tip", task_axes="yz")
    assert robot.task_axes == (1, 2) and robot.end_effector == "hand_tip"
    assert robot.total_mass() == pytest.approx(reference.total_mass(), rel=0, abs=0)
    assert robot.frame_names == reference.frame_names


def test_view_help_explains_run_dir():
    view = next(
        a
        for a in build_parser()._subparsers._group_actions[0].choices["view"]._actions
        if a.dest == "run_dir"
    )
    assert view.help and "pmp-pin run" in view.help


def test_start_posture_range_error_is_in_degrees(capsys):
    config = str(ROOT / "configs" / "paper" / "fig3.yaml")
    assert main(["validate", config, "--set", "robot.posture.elbow=200"]) == 2
    err = capsys.readouterr().err
    assert "robot.posture: start posture puts joint 'elbow' at 200.0 deg" in err
    assert "beyond its range [0.0 deg, 120.0 deg]" in err
