"""docs/config.md is generated from the schema: it is current, and it says what the code does."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location(
        "make_config_doc", ROOT / "tools/make_config_doc.py"
    )
    tool = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_config_doc", tool)
    spec.loader.exec_module(tool)
    return tool


def test_docs_config_is_up_to_date(capsys):
    assert _tool().main(["--check"]) == 0, capsys.readouterr().out


def test_the_check_fails_on_a_stale_page(tmp_path, monkeypatch, capsys):
    tool = _tool()
    page = tmp_path / "config.md"
    page.write_text(tool.PAGE.read_text().replace("`3e5`", "`20000.0`", 1))
    monkeypatch.setattr(tool, "PAGE", page)
    assert tool.main(["--check"]) == 1  # a default copied by hand and then changed: stale
    assert "docs/config.md is stale" in capsys.readouterr().out
    assert tool.main([]) == 0 and tool.main(["--check"]) == 0  # written again: current


def test_the_page_holds_the_codes_defaults_and_the_example_file():
    from pmp_pin.config import IntegratorSpec
    from pmp_pin.fields.feet import DEFAULT_ROTATIONAL_STIFFNESS, DEFAULT_STIFFNESS
    from pmp_pin.grid import DEFAULT_RECORD_DT

    tool = _tool()
    page = tool.render()
    assert DEFAULT_STIFFNESS == 3e5 and DEFAULT_ROTATIONAL_STIFFNESS == 3e4
    assert "| `feet.stiffness` | number > 0 | `3e5` | N/m |" in page
    assert "| `feet.rotational_stiffness` | number > 0 | `3e4` | N m/rad |" in page
    assert IntegratorSpec.model_fields["record_dt"].default is None  # the default is in words
    assert f"| `record_dt` | number > 0 | max(`dt`, {DEFAULT_RECORD_DT}) | s |" in page
    example = (ROOT / "configs/paper/fig3.yaml").read_text()
    assert f"```yaml\n{example.rstrip()}\n```" in page  # the complete example is the file


def test_every_documented_key_says_what_it_means():
    tool = _tool()
    missing = []
    for name, (model, keys, _) in tool.TABLES.items():
        rows = tool.fields_rows() if model is None else tool.model_rows(model, keys, {})
        missing += [f"{name}: {row[0]}" for row in rows if not row[4]]
    assert not missing, f"keys without a meaning (give option(..., meaning)): {missing}"
