"""Hostile output paths: never replace what no run wrote, check --out before planning, atomic and
concurrent replacement, umask modes, safe variant names, repeated interrupts, what may be removed.
"""

import ast
import hashlib
import json
import multiprocessing
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, STANDING
from conftest import one_error_line as error_line

from pmp_pin import output, run_folder
from pmp_pin.cli import main
from pmp_pin.config import SUITE_ENTRIES, load_config
from pmp_pin.errors import OutputError
from pmp_pin.output import write_run
from pmp_pin.run_folder import MARKER, foreign_content, read_marker
from pmp_pin.runner import run

QUIET = ["--no-html", "--no-plots", "--quiet"]
NOT_A_RUN = "is not a run folder (use another --out, or --force to replace it)"
NEVER = "a run never replaces it, even with --force (use another --out)"
HIDDEN = re.compile(r"^\..*\.[0-9a-f]{8}\.(tmp|old|probe)$")
PLANAR = {
    "urdf": str(ROOT / "urdf" / "planar7.urdf"),
    "end_effector": "hand_tip",
    "task_axes": ["y", "z"],
    "posture": dict(STANDING),
}


def write_config(folder: Path, name: str = "fast", **sections) -> Path:
    """A short planar reach (0.14 m in 0.3 s) written to ``folder/<name>.yaml``."""
    data = {
        "name": name,
        "robot": PLANAR,
        "support": {"com_interval": [-0.05, 0.25]},
        "task": {"offset": [0.1, -0.1], "duration": 0.3},
        **sections,
    }
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    """One planned short reach (its config in a folder of its own)."""
    return run(load_config(write_config(tmp_path_factory.mktemp("cfg"))), progress=False)


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """A suite of two variants."""
    path = write_config(
        tmp_path_factory.mktemp("suite"),
        "suite",
        variants=[{"name": "near"}, {"name": "far", "task": {"offset": [0.12, -0.1]}}],
    )
    return run(load_config(path), progress=False)


@pytest.fixture
def no_planning(monkeypatch):
    """Fail the test if a command starts planning."""

    def refuse(*args, **kwargs):
        pytest.fail("the command planned before it checked --out")

    monkeypatch.setattr("pmp_pin.runner.run", refuse)


# ---------------------------------------------------------------------- what may be replaced
def test_a_folder_with_user_files_is_refused_before_planning(tmp_path, capsys, no_planning):
    config = write_config(tmp_path / "cfg")
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.txt").write_text("x")
    assert main(["run", str(config), "--out", str(precious), *QUIET]) == 2
    assert error_line(capsys) == f"pmp-pin: error: --out: {precious} {NOT_A_RUN}"
    assert (precious / "thesis.txt").read_text() == "x"
    assert entries(tmp_path) == ["cfg", "precious"]


def test_a_suite_is_checked_the_same_way_before_planning(tmp_path, capsys, no_planning):
    config = write_config(tmp_path / "cfg", variants=[{"name": "a"}, {"name": "b"}])
    (tmp_path / "precious").mkdir()
    (tmp_path / "precious" / "a").mkdir()  # even a folder shaped like the suite's
    assert main(["run", str(config), "--out", str(tmp_path / "precious"), *QUIET]) == 2
    assert error_line(capsys) == f"pmp-pin: error: --out: {tmp_path / 'precious'} {NOT_A_RUN}"
    assert main(["run", str(config), "--out", str(tmp_path / "cfg"), "--force", *QUIET]) == 2
    assert error_line(capsys).endswith(f"holds the config file {config}; {NEVER}")


def test_an_empty_folder_no_run_wrote_is_refused_too(tmp_path, capsys, no_planning):
    config = write_config(tmp_path / "cfg")
    (tmp_path / "empty").mkdir()
    assert main(["run", str(config), "--out", str(tmp_path / "empty"), *QUIET]) == 2
    assert error_line(capsys).endswith(NOT_A_RUN)


@pytest.mark.parametrize("force", [False, True])
@pytest.mark.parametrize(
    ("out", "what"),
    [
        (".", "is the current folder"),
        ("{cwd}", "is the current folder"),
        ("..", "holds the current folder"),
        ("{tmp}", "holds the current folder"),
        ("/", "is the root folder"),
        ("{home}", "is the home folder"),
        ("{cfg}", "holds the config file {config}"),
        ("{cfg}/..", "is the current folder"),
        ("{config}", "is the config file {config}"),
        ("sub/..", "is the current folder"),
        ("sub/../sub/..", "is the current folder"),
    ],
)
def test_protected_folders_are_never_replaced(
    out, what, force, tmp_path, capsys, monkeypatch, no_planning
):
    work = tmp_path / "work"
    config = write_config(work / "configs")
    (work / "sub").mkdir()
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    names = {"cwd": work, "tmp": tmp_path, "home": home, "cfg": work / "configs", "config": config}
    out = out.format(**names)
    argv = ["run", str(config), "--out", out, *QUIET] + (["--force"] if force else [])
    assert main(argv) == 2
    assert error_line(capsys) == f"pmp-pin: error: --out: {out} {what.format(**names)}; {NEVER}"
    assert config.is_file() and (work / "sub").is_dir()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        ("file", "{out} exists and is not a folder (use another --out)"),
        ("file_force", "{out} exists and is not a folder (use another --out)"),
        ("under_file", "{out}: cannot create the folder: {file} is not a folder"),
        ("deep_under_file", "{out}: cannot create the folder: {file} is not a folder"),
        ("proc", "{out}: cannot write in /proc: "),
        ("long", "{out}: the folder name is longer than 255 bytes"),
        ("fifo", "{out} exists and is not a folder (use another --out)"),
    ],
)
def test_unusable_out_paths_exit_2_naming_out_before_planning(
    make, message, tmp_path, capsys, no_planning
):
    config = write_config(tmp_path / "cfg")
    file = tmp_path / "file"
    file.write_text("keep me")
    out = {
        "file": file,
        "file_force": file,
        "under_file": file / "x",
        "deep_under_file": file / "x" / "y",
        "proc": Path("/proc/pmp-pin-x"),
        "long": tmp_path / ("x" * 300),
        "fifo": tmp_path / "fifo",
    }[make]
    if make == "fifo":
        os.mkfifo(out)
    argv = ["run", str(config), "--out", str(out), *QUIET]
    assert main(argv + (["--force"] if make == "file_force" else [])) == 2
    line = error_line(capsys)
    assert line.startswith("pmp-pin: error: --out: " + message.format(out=out, file=file))
    assert file.read_text() == "keep me"
    assert set(entries(tmp_path)) <= {"cfg", "file", "fifo"}


@pytest.mark.skipif(not os.path.ismount("/proc"), reason="needs /proc mounted")
@pytest.mark.parametrize("force", [False, True])
def test_a_mount_point_is_never_replaced(force, tmp_path, capsys, no_planning):
    config = write_config(tmp_path / "cfg")
    argv = ["run", str(config), "--out", "/proc", *QUIET] + (["--force"] if force else [])
    assert main(argv) == 2
    assert error_line(capsys) == (
        "pmp-pin: error: --out: /proc is a mount point; a run never replaces it, even with "
        "--force (use a folder inside it)"
    )


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write in a read-only folder")
def test_an_unwritable_parent_is_refused_before_planning(tmp_path, capsys, no_planning):
    config = write_config(tmp_path / "cfg")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main(["run", str(config), "--out", str(locked / "run"), *QUIET]) == 2
        line = error_line(capsys)
        assert (
            line
            == f"pmp-pin: error: --out: {locked / 'run'}: cannot write in {locked}: Permission denied"
        )
    finally:
        locked.chmod(0o755)


def test_a_parent_that_refuses_new_folders_is_refused_before_planning(
    tmp_path, capsys, no_planning, monkeypatch
):
    """The same check as above, for root too (root may write in a 0o555 folder)."""

    def refuse(parent, prefix, suffix):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(run_folder, "make_unique_dir", refuse)
    config = write_config(tmp_path / "cfg")
    out = tmp_path / "new" / "run"
    assert main(["run", str(config), "--out", str(out), *QUIET]) == 2
    line = error_line(capsys)
    assert line == f"pmp-pin: error: --out: {out}: cannot write in {tmp_path}: Permission denied"
    assert entries(tmp_path) == ["cfg"]


def test_a_run_folder_is_replaced_and_a_folder_with_added_or_changed_files_is_not(tmp_path, result):
    out = tmp_path / "run"
    write_run(result, out, html=False, plots=False)
    inode = out.stat().st_ino
    write_run(result, out, html=False, plots=False)  # a run folder: replaced
    assert out.stat().st_ino != inode and foreign_content(out) is None
    (out / ".DS_Store").write_text("desktop litter")  # still a run folder
    write_run(result, out, html=False, plots=False)
    assert entries(tmp_path) == ["run"]

    (out / "notes.txt").write_text("mine")
    (out / "analysis").mkdir()
    with pytest.raises(OutputError) as err:
        write_run(result, out, html=False, plots=False)
    assert str(err.value) == (
        f"--out: {out} holds files no run wrote: analysis/, notes.txt "
        "(move them, use another --out, or --force to replace it)"
    )
    (out / "notes.txt").unlink()
    (out / "analysis").rmdir()
    with open(out / "metrics.json", "a") as f:
        f.write(" ")  # edited by hand
    with pytest.raises(OutputError, match=r"holds files no run wrote: metrics\.json \(changed\)"):
        write_run(result, out, html=False, plots=False)
    (out / MARKER).write_text("{not json")
    with pytest.raises(OutputError, match=re.escape(NOT_A_RUN)):
        write_run(result, out, html=False, plots=False)
    assert (out / "metrics.json").read_text().endswith(" ")  # every refusal kept the folder
    assert entries(tmp_path) == ["run"]
    write_run(result, out, html=False, plots=False, force=True)
    assert foreign_content(out) is None


def test_the_marker_names_the_version_the_config_and_every_file(tmp_path, suite):
    import pmp_pin

    out = tmp_path / "run"
    write_run(suite, out, html=False, plots=False)
    data = json.loads((out / MARKER).read_text())
    assert data["pmp_pin"] == pmp_pin.__version__
    assert data["name"] == "suite"
    assert data["config"] == str(suite.config.path.resolve())
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert set(data["files"]) == files - {MARKER}
    assert data["folders"] == ["far", "near"]
    assert {"summary.json", "near/metrics.json", "far/trajectory.npz"} < set(data["files"])
    entry = data["files"]["near/metrics.json"]
    assert entry["size"] == (out / "near" / "metrics.json").stat().st_size
    assert (
        entry["sha256"] == hashlib.sha256((out / "near" / "metrics.json").read_bytes()).hexdigest()
    )
    assert read_marker(out)["files"] == data["files"]


def test_force_replaces_a_user_folder_and_a_link_but_not_what_the_link_points_to(tmp_path, capsys):
    config = write_config(tmp_path / "cfg")
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.txt").write_text("x")
    link = tmp_path / "link"
    link.symlink_to(precious)
    assert main(["run", str(config), "--out", str(link), *QUIET]) == 2
    assert error_line(capsys) == f"pmp-pin: error: --out: {link} {NOT_A_RUN}"
    assert main(["run", str(config), "--out", str(link), "--force", *QUIET]) == 0
    assert link.is_dir() and not link.is_symlink() and (link / "metrics.json").is_file()
    assert (precious / "thesis.txt").read_text() == "x"  # the link's target is untouched
    assert main(["run", str(config), "--out", str(precious), "--force", *QUIET]) == 0
    assert not (precious / "thesis.txt").exists() and foreign_content(precious) is None
    assert entries(tmp_path) == ["cfg", "link", "precious"]


def test_missing_parents_are_created_and_removed_again_when_the_run_fails(
    tmp_path, result, monkeypatch
):
    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(output, "trajectory_arrays", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        write_run(result, tmp_path / "a" / "b" / "run", html=False, plots=False)
    assert entries(tmp_path) == []
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "mine.txt").write_text("x")
    with pytest.raises(RuntimeError, match="disk full"):
        write_run(result, tmp_path / "a" / "b" / "run", html=False, plots=False)
    assert entries(tmp_path / "a") == ["mine.txt"]  # only what this call created went


# ---------------------------------------------------------------------- atomic and concurrent
def test_a_failed_swap_leaves_the_old_run_in_place(tmp_path, result, monkeypatch):
    out = tmp_path / "run"
    write_run(result, out, html=False, plots=False)
    before = out.stat().st_ino
    real = run_folder.renameat2

    def failing(src, dst, flags):
        if flags == run_folder._RENAME_EXCHANGE:
            raise OSError(5, "Input/output error")
        return real(src, dst, flags)

    monkeypatch.setattr(run_folder, "renameat2", failing)
    with pytest.raises(OutputError, match="cannot put the run in place: Input/output error"):
        write_run(result, out, html=False, plots=False)
    assert out.stat().st_ino == before and foreign_content(out) is None
    assert entries(tmp_path) == ["run"]


def test_without_the_exchange_a_failed_second_rename_puts_the_old_run_back(
    tmp_path, result, monkeypatch
):
    out = tmp_path / "run"
    write_run(result, out, html=False, plots=False)
    before = out.stat().st_ino
    monkeypatch.setattr(run_folder, "renameat2", lambda src, dst, flags: False)
    real = os.rename

    def failing(src, dst):
        if Path(src).name.endswith(".tmp") and Path(dst) == out:
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(os, "rename", failing)
    with pytest.raises(OutputError, match="No space left on device"):
        write_run(result, out, html=False, plots=False)
    assert out.stat().st_ino == before and foreign_content(out) is None
    assert entries(tmp_path) == ["run"]
    monkeypatch.setattr(os, "rename", real)
    write_run(result, out, html=False, plots=False)  # the fallback replaces a run
    assert out.stat().st_ino != before and entries(tmp_path) == ["run"]


def _concurrent_writer(result, out, barrier, results):
    try:
        barrier.wait(timeout=60)
        write_run(result, out, html=False, plots=False)
        results.put("ok")
    except BaseException as exc:  # reported to the test
        results.put(f"{type(exc).__name__}: {exc}")


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "fallback"])
@pytest.mark.parametrize("existing", [False, True], ids=["new", "replace"])
def test_concurrent_writers_leave_exactly_one_complete_run(
    exchange, existing, tmp_path, result, monkeypatch
):
    if exchange and run_folder._libc_renameat2() is None:
        pytest.skip("no renameat2 in this C library")
    if not exchange:
        monkeypatch.setattr(run_folder, "renameat2", lambda src, dst, flags: False)
    out = tmp_path / "run"
    if existing:
        write_run(result, out, html=False, plots=False)
    ctx = multiprocessing.get_context("fork")
    n = 16
    barrier, results = ctx.Barrier(n), ctx.Queue()
    procs = [
        ctx.Process(target=_concurrent_writer, args=(result, out, barrier, results))
        for _ in range(n)
    ]
    for p in procs:
        p.start()
    outcomes = [results.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert outcomes == ["ok"] * n
    assert entries(tmp_path) == ["run"]  # no .tmp, .old or .probe left
    assert foreign_content(out) is None
    assert {"metrics.json", "trajectory.npz", "config.yaml", MARKER} == set(entries(out))


def test_the_check_before_planning_looks_again_at_a_folder_another_run_is_swapping(
    tmp_path, result, monkeypatch
):
    """A file vanishing under the unlocked walk (another writer's swap) is not an error."""
    out = write_run(result, tmp_path / "run", html=False, plots=False)
    real = run_folder.replace_problem
    calls = []

    def swapping(target, st, *, force):
        calls.append(target)
        if len(calls) == 1:  # the other writer renamed the old run away under our walk
            raise FileNotFoundError(2, "No such file or directory", str(target / MARKER))
        return real(target, st, force=force)

    monkeypatch.setattr(run_folder, "replace_problem", swapping)
    assert run_folder.check_out(out) == out
    assert len(calls) == 2

    def vanished(target, st, *, force):  # the folder is gone for good: nothing to replace
        shutil.rmtree(target, ignore_errors=True)
        raise FileNotFoundError(2, "No such file or directory", str(target / MARKER))

    monkeypatch.setattr(run_folder, "replace_problem", vanished)
    assert run_folder.check_out(out) == out
    assert not out.exists()


def test_a_folder_that_never_stops_changing_is_refused_naming_out(tmp_path, result, monkeypatch):
    out = write_run(result, tmp_path / "run", html=False, plots=False)

    def always(target, st, *, force):
        raise FileNotFoundError(2, "No such file or directory", str(target / MARKER))

    monkeypatch.setattr(run_folder, "replace_problem", always)
    monkeypatch.setattr(run_folder.time, "sleep", lambda s: None)
    with pytest.raises(OutputError, match="kept changing while it was checked") as err:
        run_folder.check_out(out)
    assert err.value.key == "--out"
    assert (out / MARKER).is_file()  # nothing touched


# ---------------------------------------------------------------------- modes, pages
@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_run_folders_follow_the_umask(umask, tmp_path, suite):
    from pmp_pin.viewer.page import write_text_atomic

    old = os.umask(umask)
    try:
        out = write_run(suite, tmp_path / "run", html=False, plots=False)
        write_text_atomic(out / "page.html", "<!DOCTYPE html>\n")
    finally:
        os.umask(old)
    modes = {
        p.relative_to(out).as_posix(): stat.S_IMODE(p.stat().st_mode)
        for p in [out, *out.rglob("*")]
    }
    for name, mode in modes.items():
        expected = (0o777 if (out / name).is_dir() else 0o666) & ~umask
        assert mode == expected, f"{name}: {oct(mode)} != {oct(expected)}"
    assert len(modes) > 5


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory, result):
    folder = tmp_path_factory.mktemp("saved") / "run"
    write_run(result, folder, html=False, plots=False)
    return folder


def test_view_never_clobbers_a_file_that_is_not_a_pmp_pin_page(saved_run, tmp_path, capsys):
    notes = tmp_path / "notes.html"
    notes.write_text("<html>my notes</html>")
    assert main(["view", str(saved_run), "--out", str(notes)]) == 2
    assert error_line(capsys) == (
        f"pmp-pin: error: --out: {notes} is not a page pmp-pin wrote "
        "(use another --out, or --force to replace it)"
    )
    assert notes.read_text() == "<html>my notes</html>"
    assert main(["view", str(saved_run), "--out", str(tmp_path)]) == 2
    assert (
        error_line(capsys)
        == f"pmp-pin: error: --out: {tmp_path} is a folder (pass the HTML file to write)"
    )
    for name in ("config.yaml", "trajectory.npz", MARKER):
        target = saved_run / name
        assert main(["view", str(saved_run), "--out", str(target), "--force"]) == 2
        assert "pmp-pin view never replaces it, even with --force" in error_line(capsys)
    assert foreign_content(saved_run) is None

    page = tmp_path / "page.html"
    assert main(["view", str(saved_run), "--out", str(page)]) == 0
    capsys.readouterr()
    assert run_folder.is_pmp_pin_page(page)
    assert main(["view", str(saved_run), "--out", str(page)]) == 0  # our page: replaced
    assert main(["view", str(saved_run), "--out", str(notes), "--force"]) == 0
    assert run_folder.is_pmp_pin_page(notes)
    assert main(["view", str(saved_run)]) == 0  # RUN_DIR/scene.html, a page: still a run folder
    capsys.readouterr()
    assert (saved_run / "scene.html").is_file() and foreign_content(saved_run) is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.html", "page.html"]


# ---------------------------------------------------------------------- variant names
@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("../x", "must be letters, digits, '_', '-' or '.' (it names a folder), got '../x'"),
        ("a/b", "must be letters, digits, '_', '-' or '.' (it names a folder), got 'a/b'"),
        (".", "must be letters, digits, '_', '-' or '.' (it names a folder), got '.'"),
        ("..", "must be letters, digits, '_', '-' or '.' (it names a folder), got '..'"),
        (".hidden", "must not start with '.' (it names a folder), got '.hidden'"),
        (MARKER, "must not start with '.' (it names a folder), got '.pmp-pin-run'"),
        ("summary.json", "'summary.json' names the suite's own summary.json; pick another name"),
        ("Summary.MD", "'Summary.MD' names the suite's own summary.md; pick another name"),
        ("config.yaml", "names the suite's own config.yaml"),
        ("figures", "names the suite's own figures"),
        ("notes.txt", "names the suite's own NOTES.txt"),
        ("scene.html", "names the suite's own scene.html"),
        ("trajectory.npz", "names the suite's own trajectory.npz"),
        ("x" * 101, "is 101 characters long, at most 100 (it names a folder)"),
    ],
)
def test_unsafe_variant_names_are_refused_at_validation(name, fragment, tmp_path, capsys):
    config = write_config(tmp_path, variants=[{"name": "ok"}, {"name": name}])
    prefix = f"pmp-pin: error: {config}: variants[1].name: "
    assert main(["validate", str(config)]) == 2
    line = error_line(capsys)
    assert line.startswith(prefix) and fragment in line, line
    assert main(["run", str(config), "--out", str(tmp_path / "out"), *QUIET]) == 2
    assert error_line(capsys) == line
    assert entries(tmp_path) == ["fast.yaml"]


def test_variant_names_differing_only_in_case_are_refused(tmp_path, capsys):
    config = write_config(tmp_path, variants=[{"name": "Fast"}, {"name": "fast"}])
    assert main(["validate", str(config)]) == 2
    assert error_line(capsys) == (
        f"pmp-pin: error: {config}: variants: variant names must differ in more than letter case "
        "(they name folders), repeated: Fast, fast"
    )


def test_no_variant_name_may_collide_with_what_a_suite_writes(tmp_path, suite, monkeypatch):
    from pmp_pin.viewer.export import _page_targets

    def figures(result, folder):  # where the figures go, not the figures (they take seconds)
        (Path(folder) / "q.png").parent.mkdir(parents=True)
        (Path(folder) / "q.png").write_bytes(b"png")

    monkeypatch.setattr("pmp_pin.plots.write_figures", figures)
    out = write_run(suite, tmp_path / "suite", html=False, plots=True)
    own = set(entries(out)) - set(suite.variants) - {MARKER}
    assert own <= set(SUITE_ENTRIES), own - set(SUITE_ENTRIES)
    assert {"summary.json", "summary.md", "config.yaml", "figures"} <= own
    index, _ = _page_targets(out, None)[0]  # pmp-pin view writes the suite's index there
    assert index.parent == out and index.name in SUITE_ENTRIES
    assert {"metrics.json", "trajectory.npz"} <= set(entries(out / "near"))  # what view reads


def test_validate_and_run_name_a_variants_error_the_same_way(tmp_path, capsys):
    config = write_config(
        tmp_path, variants=[{"name": "ok"}, {"name": "wrist", "robot": {"end_effector": "hand_tp"}}]
    )
    assert main(["validate", str(config)]) == 2
    line = error_line(capsys)
    assert line.startswith(
        f"pmp-pin: error: {config}: variants[1].robot.end_effector: unknown frame"
    )
    assert main(["run", str(config), "--out", str(tmp_path / "out"), *QUIET]) == 2
    assert error_line(capsys) == line
    assert entries(tmp_path) == ["fast.yaml"]


# ---------------------------------------------------------------------- interrupts
FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
BURST = ["SIGINT"] * 4 + ["SIGTERM"] + ["SIGINT"] * 4 + ["SIGTERM"] * 2


def _children(pid: int) -> list[int]:
    kids = []
    for stat_file in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat_file.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat_file.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def _start(argv: list[str], code: str | None = None, group: bool = False) -> subprocess.Popen:
    prefix = [sys.executable, "-c", code] if code else [sys.executable, "-m", "pmp_pin.cli"]
    return subprocess.Popen(
        prefix + argv,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
        start_new_session=group,  # its own process group, as a terminal's Ctrl-C reaches it
    )


def _wait_for(proc: subprocess.Popen, ready, what: str, timeout: float = 120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, f"ended before {what}: {proc.communicate()}"
        found = ready()
        if found:
            return found
        time.sleep(0.02)
    proc.kill()
    pytest.fail(f"never reached {what}")


def _burst(proc: subprocess.Popen, group: bool = False) -> tuple[int, str]:
    for name in BURST:
        try:
            if group:  # the command and its workers, like Ctrl-C in a terminal
                os.killpg(proc.pid, getattr(signal, name))
            else:
                proc.send_signal(getattr(signal, name))
        except ProcessLookupError:
            break
        time.sleep(0.002)
    _, stderr = proc.communicate(timeout=120)
    return proc.returncode, stderr


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize(
    ("group", "after_s"),
    [(False, 0.0), (True, 0.0), (True, 0.5)],
    ids=["command-while-forking", "group-while-forking", "group-while-planning"],
)
def test_a_burst_of_signals_during_the_adaptation_exits_130_with_one_line(group, after_s, tmp_path):
    out = tmp_path / "run"
    proc = _start(
        [
            "run",
            str(FIG3),
            "--out",
            str(out),
            "--no-html",
            "--no-plots",
            "--set",
            "integrator.method=euler",  # slow plans: the adaptation lasts well over a minute
            "--set",
            "integrator.dt=1e-4",
            "--set",
            "adaptation.workers=2",
        ],
        group=group,
    )
    workers = _wait_for(proc, lambda: _children(proc.pid), "the adaptation's workers")
    time.sleep(after_s)
    code, stderr = _burst(proc, group)
    assert code == 130
    assert stderr == "pmp-pin: interrupted (SIGINT); no output written\n"
    assert list(tmp_path.iterdir()) == []
    time.sleep(0.5)
    assert not [w for w in workers if _alive(w)], "adaptation workers outlived the command"


SLOW_WRITE = """
import sys, time
import pmp_pin.output as output
write_json = output.write_json
def slow(path, data):
    write_json(path, data)
    time.sleep(60)
output.write_json = slow
from pmp_pin.cli import console
console()
"""


def test_a_burst_of_signals_while_the_run_folder_is_written_leaves_nothing(tmp_path):
    config = write_config(tmp_path / "cfg")
    out = tmp_path / "run"
    proc = _start(["run", str(config), "--out", str(out), *QUIET], code=SLOW_WRITE)
    _wait_for(proc, lambda: list(tmp_path.glob(".run.*.tmp/metrics.json")), "a half-written folder")
    code, stderr = _burst(proc)
    assert code == 130
    assert stderr == "pmp-pin: interrupted (SIGINT); no output written\n"
    assert entries(tmp_path) == ["cfg"]


@pytest.fixture
def counting_handler():
    """SIGINT counted, not raised (like the CLI's handler after the first signal)."""
    seen = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    yield seen
    signal.signal(signal.SIGINT, previous)


def test_a_signal_held_during_the_swap_cancels_it_before_and_not_after(
    tmp_path, result, counting_handler, monkeypatch
):
    out = tmp_path / "run"
    write_run(result, out, html=False, plots=False)
    inode = out.stat().st_ino
    lock = run_folder._parent_lock

    def signalled_lock(parent, waiting):  # a signal arrives while the swap waits for the lock
        signal.raise_signal(signal.SIGINT)
        assert counting_handler == []  # held
        return lock(parent, waiting)

    with monkeypatch.context() as m:
        m.setattr(run_folder, "_parent_lock", signalled_lock)
        with pytest.raises(KeyboardInterrupt, match="before the run folder was put in place"):
            write_run(result, out, html=False, plots=False)
    assert counting_handler == [signal.SIGINT]  # delivered once the swap was cancelled
    assert out.stat().st_ino == inode and entries(tmp_path) == ["run"]

    def late(folder):  # a signal once the new folder is in place: held until the swap is done
        assert folder == out and foreign_content(out) is None
        signal.raise_signal(signal.SIGINT)
        signal.raise_signal(signal.SIGINT)
        assert counting_handler == [signal.SIGINT]

    write_run(result, out, html=False, plots=False, on_commit=late)
    assert counting_handler == [signal.SIGINT] * 3
    assert out.stat().st_ino != inode and entries(tmp_path) == ["run"]


def test_a_raising_handler_sees_the_held_signal_after_a_complete_swap(tmp_path, result):
    def interrupt(signum, frame):
        raise KeyboardInterrupt("late")

    previous = signal.signal(signal.SIGINT, interrupt)
    out = tmp_path / "run"
    try:
        with pytest.raises(KeyboardInterrupt, match="late"):
            write_run(
                result,
                out,
                html=False,
                plots=False,
                on_commit=lambda folder: signal.raise_signal(signal.SIGINT),
            )
    finally:
        signal.signal(signal.SIGINT, previous)
    assert foreign_content(out) is None and entries(tmp_path) == ["run"]  # complete, no debris


def test_an_interrupt_lost_in_a_callback_still_stops_the_command(tmp_path, capsys, monkeypatch):
    """An interrupt raised inside a ctypes callback (the JIT compiler) never reaches the CLI."""
    import pmp_pin.cli as cli

    def swallowed(config, progress, **options):
        cli._signals.received.append("SIGINT")  # what the handler does, then its raise is lost
        sys.unraisablehook(
            type("Info", (), {"exc_type": cli.Interrupted, "exc_value": cli.Interrupted("x")})
        )
        assert not cli._signals.raised  # the next signal raises again
        return real(config, progress=progress, **options)

    real = run
    monkeypatch.setattr("pmp_pin.runner.run", swallowed)
    config = write_config(tmp_path / "cfg")
    previous = signal.getsignal(signal.SIGINT)
    try:
        assert main(["run", str(config), "--out", str(tmp_path / "run"), *QUIET]) == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert error_line(capsys) == "pmp-pin: interrupted (SIGINT); no output written"
    assert entries(tmp_path) == ["cfg"]


# ---------------------------------------------------------------------- what may be removed
REMOVERS = {"rmtree", "unlink", "rmdir", "remove", "removedirs", "rename", "renames", "renameat2"}
ALLOWED = {
    ("run_folder.py", "_check_parent"): {"rmdir"},  # its own probe folder
    ("run_folder.py", "_swap"): {"rename", "renameat2"},  # the staging folder into place
    ("run_folder.py", "_remove_ours"): {"rmtree", "unlink"},  # a hidden folder of ours
    ("run_folder.py", "_remove_parents"): {"rmdir"},  # empty parents this call created
    ("page.py", "write_text_atomic"): {"replace", "unlink"},  # its own temporary page
    ("table.py", "write_table"): {"replace", "unlink"},  # its own temporary results table
    ("hulls.py", "_write"): {"replace", "unlink"},  # its own temporary file in its cache
}


def _removals(path: Path) -> set[tuple[str, str, str]]:
    found = set()
    for func in ast.walk(ast.parse(path.read_text())):
        if not isinstance(func, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(func):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute | ast.Name):
                name = node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id
                on_os = isinstance(node.func, ast.Attribute) and getattr(
                    node.func.value, "id", ""
                ) in ("os", "shutil")
                path_like = len(node.args) == 1 and not node.keywords  # Path.replace(target)
                if (
                    name in REMOVERS - {"remove", "removedirs"}
                    or (name in ("remove", "removedirs") and on_os)
                    or (name == "replace" and (on_os or path_like))
                ):
                    found.add((path.name, func.name, name))
    return found


def test_only_run_folder_and_the_page_writer_remove_or_rename_anything():
    found = set()
    for path in sorted((ROOT / "pmp_pin").rglob("*.py")):
        found |= _removals(path)
    unexpected = {f for f in found if f[2] not in ALLOWED.get(f[:2], set())}
    assert not unexpected, f"removes or renames outside the audited places: {unexpected}"
    assert {f[:2] for f in found} == set(ALLOWED)  # the audit list has no stale entries


def test_every_removal_is_of_something_this_process_created(tmp_path, result, monkeypatch):
    removed: list[Path] = []
    real = {"rmtree": shutil.rmtree, "rmdir": os.rmdir, "unlink": os.unlink}

    def spy(kind):
        def call(path, *args, **kwargs):
            if kwargs.get("dir_fd") is None:  # rmtree's own steps inside a folder pass dir_fd
                removed.append(Path(path))
            return real[kind](path, *args, **kwargs)

        return call

    monkeypatch.setattr(shutil, "rmtree", spy("rmtree"))
    monkeypatch.setattr(os, "rmdir", spy("rmdir"))
    monkeypatch.setattr(os, "unlink", spy("unlink"))
    created = [tmp_path / "a", tmp_path / "a" / "b"]
    out = created[-1] / "run"

    with monkeypatch.context() as m:  # a failed run: its staging folder and new parents go
        m.setattr(output, "trajectory_arrays", lambda r: 1 / 0)
        with pytest.raises(ZeroDivisionError):
            write_run(result, out, html=False, plots=False)
    write_run(result, out, html=False, plots=False)  # new
    write_run(result, out, html=False, plots=False)  # replaced: the old one is swapped out
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.txt").write_text("x")
    with pytest.raises(OutputError):
        write_run(result, precious, html=False, plots=False)
    assert (precious / "thesis.txt").exists()
    link = tmp_path / "link"
    link.symlink_to(precious)
    write_run(result, link, html=False, plots=False, force=True)
    from pmp_pin.viewer.page import write_text_atomic

    with monkeypatch.context() as m:
        m.setattr(os, "replace", lambda src, dst: 1 / 0)
        with pytest.raises(ZeroDivisionError):
            write_text_atomic(tmp_path / "page.html", "<!DOCTYPE html>\n")

    assert removed, "the spies saw nothing"
    for path in removed:
        ours = HIDDEN.match(path.name) or re.match(r"^\.page\.html\.[0-9a-f]{8}\.tmp$", path.name)
        assert ours or path in created, f"removed {path}, which this process did not create"
    assert (precious / "thesis.txt").exists() and foreign_content(link) is None
    assert sorted(entries(tmp_path)) == ["a", "link", "precious"]
    assert entries(out.parent) == ["run"]


ENDING_A_POOL = """
import multiprocessing, os, signal, sys, time
from pmp_pin.adaptation import POOL_GRACE_S, _end_pool, _resolve_prctl, _worker_init
_resolve_prctl()
pool = multiprocessing.get_context("fork").Pool(2, _worker_init)
pool.map(abs, [1, 2])  # the workers are up and idle: one waits for a task holding the queue lock
first = [w.pid for w in pool._pool]
for pid in first:
    os.kill(pid, signal.SIGTERM)  # as a SIGTERM to the whole process group reaches them
time.sleep(0.3)  # the pool starts new workers
start = time.monotonic()
_end_pool(pool)
print(round(time.monotonic() - start, 2), 2 * POOL_GRACE_S, *[w.pid for w in pool._pool])
"""


def test_ending_the_pool_after_its_workers_were_signalled_never_hangs_or_leaves_orphans():
    for _ in range(3):  # each try: SIGTERM to idle workers, new workers, then the pool's end
        done = subprocess.run(
            [sys.executable, "-c", ENDING_A_POOL],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 0 and done.stderr == "", done.stderr
        seconds, limit, *workers = done.stdout.split()
        assert float(seconds) <= float(limit) + 1.0
        time.sleep(0.5)  # the workers of an ended parent get SIGTERM (PR_SET_PDEATHSIG)
        assert not [w for w in workers if _alive(int(w))], "workers outlived their parent"
