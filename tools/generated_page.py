"""Write a generated page, or check that it is current (the ``--check`` of the page tools)."""

from __future__ import annotations

import difflib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def write_or_check(page: Path, new: str, *, label: str, script: str, check: bool) -> int:
    """Compare ``new`` with ``page``; with ``check`` report, otherwise write it when it differs.

    Args:
        page: The page's file.
        new: Its freshly generated text.
        label: How messages name the page (``docs/config.md``).
        script: The tool that regenerates it (``tools/make_config_doc.py``).
        check: Only compare: print the first lines of the difference when stale.

    Returns:
        The exit code: 1 when ``check`` finds the page stale, else 0.
    """
    text = page.read_text() if page.exists() else ""
    if check:
        if new != text:
            diff = difflib.unified_diff(
                text.splitlines(), new.splitlines(), label, "generated", lineterm=""
            )
            print("\n".join(list(diff)[:60]))
            print(f"{label} is stale: run python {script}")
            return 1
        print(f"{label} is up to date")
        return 0
    shown = page.relative_to(ROOT) if page.is_relative_to(ROOT) else page
    if new != text:
        page.write_text(new)
        print(f"wrote {shown}")
    else:
        print(f"{shown} unchanged")
    return 0
