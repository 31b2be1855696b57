"""The examples run to completion and print what they promise (they are finite scripts)."""

import re
import subprocess
import sys

import pytest
from conftest import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(path):
    result = subprocess.run(
        [sys.executable, str(path)], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert "final error" in result.stdout


def test_the_obstacle_field_keeps_the_hand_out_of_the_ball():
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "custom_field.py")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    without, with_field = (float(x) for x in re.findall(r"ball ([+-][\d.]+) mm", out))
    assert without < 0 < with_field
