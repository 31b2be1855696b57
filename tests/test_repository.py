"""The repository's own contract: lint clean, README commands are the ones CI runs."""

import re
import subprocess
import sys

import pytest
from conftest import ROOT


@pytest.mark.parametrize("args", [["check", "."], ["format", "--check", "."]])
def test_ruff_is_clean(args):
    result = subprocess.run(
        [sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_readme_quick_start_has_the_two_commands_ci_reads():
    readme = (ROOT / "README.md").read_text()
    for marker in ("quickstart:main", "quickstart:test"):
        block = re.search(rf"<!-- {marker} -->\s*```bash\n(.+?)\n```", readme)
        assert block, marker
        assert "pip install" in block.group(1) and block.group(1).count("\n") == 0
    assert "quickstart:test" in (ROOT / ".ci" / "run").read_text()
