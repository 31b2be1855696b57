"""Run folders: marked, checked before planning, replaced atomically and only when they are ours.

A run folder carries a marker file, ``.pmp-pin-run``: JSON with the pmp-pin version, the run's name
and config file, and the size and SHA-256 of every file the run wrote. An existing ``--out`` may be
replaced only when it is such a folder and holds nothing else: no file added or changed since the
run wrote it (pages that ``pmp-pin view`` re-exported and the desktop's litter such as
``.DS_Store`` excepted). ``force=True`` replaces any folder or symbolic link, but never a protected
one: the root, the home folder, the current folder or a folder holding it, a folder holding the
config file.

A run is assembled in a hidden sibling ``.<name>.<random>.tmp`` (created with the umask's mode)
and put in place by one ``renameat2(RENAME_EXCHANGE)`` on Linux: the old folder and the new one
swap names in one step, and the old one is deleted only once the new one is in place. Where the
exchange is not available the old folder is renamed to a hidden ``.<name>.<random>.old`` first
and renamed back if the second rename fails. Writers under one parent folder take turns through
an ``flock`` on that parent folder itself (no lock file), and SIGINT/SIGTERM are held back while
a folder is swapped: a signal that arrives before the swap cancels it, one that arrives after it
is delivered once the swap is complete (:func:`pmp_pin.signals.signals_held`).

Everything this module removes it created itself: its own hidden folders (the staging folder,
and what a swap moved into it), the parent folders it made for a run that then failed (only when
empty), its probe folder.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import json
import os
import secrets
import shutil
import stat
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from .errors import OutputError
from .signals import signals_held

MARKER = ".pmp-pin-run"
"""The marker file of a run folder."""
OS_LITTER = frozenset({".DS_Store", "Thumbs.db", "desktop.ini"})
"""Files a desktop leaves in folders it shows; a run folder holding them is still a run folder."""
PAGE_GENERATOR = '<meta name="generator" content="pmp-pin'
"""How a page pmp-pin wrote starts its ``<head>`` (the version follows)."""
LOCK_TIMEOUT_S = 60.0
"""How long a writer waits for another writer of the same parent folder [s]."""
HIDDEN_STEM_MAX = 64
"""Characters of the run's name kept in the names of its hidden sibling folders."""

_MARKER_MAX_BYTES = 16 * 2**20
_UNLOCKED_RETRIES = 50
"""How often the unlocked check looks again at a folder another run is swapping."""
_PAGE_HEAD_BYTES = 4096
_LEGACY_PAGE = ('<div id="pmp-panel">', " — pmp_pin</title>")
_NOT_A_RUN = "is not a run folder (use another --out, or --force to replace it)"


# ---------------------------------------------------------------------- checks
def out_target(out: str | os.PathLike) -> Path:
    """The path a run at ``out`` renames into place: the parent resolved, the name kept.

    The last component is not resolved, so a symbolic link at ``out`` is the link itself (a run
    replaces the link, never the folder it points to); ``.``, ``..`` and ``/`` are resolved.
    """
    path = Path(out)
    if path.name in ("", ".."):
        return Path(os.path.realpath(path))
    return Path(os.path.realpath(path.parent)) / path.name


def check_out(
    out: str | os.PathLike, *, force: bool = False, protect: Iterable[str | os.PathLike] = ()
) -> Path:
    """Check that a run may be written to ``out`` (before planning; it leaves nothing behind).

    Args:
        out: The output folder.
        force: Replace a folder (or a symbolic link) that is not a run folder.
        protect: Files whose folders a run must never replace (the config being run).

    Returns:
        The target path (:func:`out_target`).

    Raises:
        OutputError: key ``--out``, for a protected folder or a mount point (even with
            ``force``), an existing file, a folder that is not a run folder (without ``force``),
            a parent that is a file or cannot be written (a probe folder is made and removed
            there), a name too long.
    """
    target = out_target(out)
    why = protected(target, protect)
    if why:
        raise OutputError(
            f"{out} {why}; a run never replaces it, even with --force (use another --out)",
            key="--out",
        )
    try:
        st = os.lstat(target)
    except OSError as exc:
        if exc.errno not in (errno.ENOENT, errno.ENOTDIR, errno.ENAMETOOLONG):
            raise OutputError(f"{out}: cannot read: {exc.strerror}", key="--out") from None
        st = None  # the parent's check says why
    if st is not None and stat.S_ISDIR(st.st_mode) and os.path.ismount(target):
        raise OutputError(
            f"{out} is a mount point; a run never replaces it, even with --force "
            "(use a folder inside it)",
            key="--out",
        )
    if st is not None:
        problem = _replace_problem_unlocked(target, st, force=force)
        if problem:
            raise OutputError(f"{out} {problem}", key="--out")
    _check_parent(target, out)
    return target


def _replace_problem_unlocked(target: Path, st: os.stat_result, *, force: bool) -> str | None:
    """:func:`replace_problem` without the parent's lock: another run may swap ``target`` meanwhile.

    A file that vanishes under the walk means another pmp-pin process is putting its run in
    place (or removing what it replaced): look again at what is there now. The check that
    decides is made again under the lock, just before the swap.
    """
    for _ in range(_UNLOCKED_RETRIES):
        try:
            return replace_problem(target, st, force=force)
        except FileNotFoundError:
            time.sleep(0.005)
            try:
                st = os.lstat(target)
            except FileNotFoundError:
                return None  # gone: nothing there to replace (the parent's check follows)
    return "kept changing while it was checked (another run is writing it; try again)"


def protected(target: Path, protect: Iterable[str | os.PathLike] = ()) -> str | None:
    """Why ``target`` may never be replaced (None when it may): what it is or holds."""
    if target.parent == target:
        return "is the root folder"
    places = []
    with contextlib.suppress(OSError):
        places.append(("the current folder", Path.cwd()))
    with contextlib.suppress(RuntimeError, KeyError):
        places.append(("the home folder", Path.home()))
    for what, place in places:
        real = Path(os.path.realpath(place))
        if target == real:
            return f"is {what}"
        if target in real.parents:
            return f"holds {what}"
    for file in protect:
        real = Path(os.path.realpath(file))
        if target == real:
            return f"is the config file {file}"
        if target in real.parents:
            return f"holds the config file {file}"
    return None


def replace_problem(target: Path, st: os.stat_result, *, force: bool) -> str | None:
    """Why the existing ``target`` (its ``lstat``) may not be replaced, or None."""
    if stat.S_ISLNK(st.st_mode):
        return None if force else _NOT_A_RUN
    if not stat.S_ISDIR(st.st_mode):
        return "exists and is not a folder (use another --out)"
    return None if force else foreign_content(target)


def foreign_content(folder: Path) -> str | None:
    """What in ``folder`` no run wrote (its message after the path), or None for a run folder."""
    marker = read_marker(folder)
    if marker is None:
        return _NOT_A_RUN
    files = marker["files"]
    dirs = set(marker["folders"])
    dirs |= {p.rsplit("/", i)[0] for p in files for i in range(1, p.count("/") + 1)}
    added: list[str] = []
    changed: list[str] = []

    def unreadable(exc: OSError) -> None:
        added.append(os.path.relpath(exc.filename or str(folder), folder))

    for root, subdirs, names in os.walk(folder, onerror=unreadable):
        rel_root = os.path.relpath(root, folder)
        for name in sorted(subdirs) + sorted(names):
            rel = name if rel_root == "." else f"{rel_root}/{name}"
            path = Path(root) / name
            st = os.lstat(path)
            if stat.S_ISDIR(st.st_mode):
                if rel not in dirs:
                    added.append(rel + "/")
                    subdirs.remove(name)  # do not list what it holds
            elif not stat.S_ISREG(st.st_mode):
                added.append(rel)  # runs write no links, sockets, devices
            elif rel == MARKER or name in OS_LITTER or name.startswith("._"):
                continue
            elif rel in files:
                if not _same(path, st, files[rel]) and not is_pmp_pin_page(path):
                    changed.append(rel)
            elif not is_pmp_pin_page(path):
                added.append(rel)
    if not added and not changed:
        return None
    listed = sorted(added) + [f"{c} (changed)" for c in sorted(changed)]
    more = f" and {len(listed) - 3} more" if len(listed) > 3 else ""
    return (
        f"holds files no run wrote: {', '.join(listed[:3])}{more} "
        "(move them, use another --out, or --force to replace it)"
    )


def read_marker(folder: Path) -> dict | None:
    """A run folder's marker (``files``: path -> size, sha256; ``folders``), or None."""
    path = folder / MARKER
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > _MARKER_MAX_BYTES:
            return None
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or "pmp_pin" not in data:
        return None
    files = data.get("files")
    if not isinstance(files, dict) or not all(
        isinstance(v, dict) and isinstance(v.get("size"), int) and isinstance(v.get("sha256"), str)
        for v in files.values()
    ):
        return None
    folders = data.get("folders", [])
    if not isinstance(folders, list) or not all(isinstance(f, str) for f in folders):
        return None
    return {**data, "files": files, "folders": folders}


def is_pmp_pin_page(path: Path) -> bool:
    """Whether ``path`` is a regular file holding an HTML page pmp-pin wrote."""
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return False
        with open(path, "rb") as f:
            head = f.read(_PAGE_HEAD_BYTES).decode("utf-8", "replace")
    except OSError:
        return False
    return head.startswith("<!DOCTYPE html>") and (
        PAGE_GENERATOR in head or any(s in head for s in _LEGACY_PAGE)
    )


def _same(path: Path, st: os.stat_result, entry: dict) -> bool:
    return st.st_size == entry["size"] and _sha256(path) == entry["sha256"]


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(2**20), b""):
            digest.update(block)
    return digest.hexdigest()


def _check_parent(target: Path, label) -> None:
    """The nearest existing folder above ``target`` is a folder this process may create in."""
    name_max = 255
    ancestor = target.parent
    while not os.path.lexists(ancestor) and ancestor.parent != ancestor:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(
            f"{label}: cannot create the folder: {ancestor} is not a folder", key="--out"
        )
    with contextlib.suppress(OSError, ValueError, AttributeError):
        name_max = os.pathconf(ancestor, "PC_NAME_MAX")
    if len(os.fsencode(target.name)) > name_max:
        raise OutputError(f"{label}: the folder name is longer than {name_max} bytes", key="--out")
    try:
        with signals_held():  # never leave the probe behind
            os.rmdir(make_unique_dir(ancestor, _hidden_stem(target.name), ".probe"))
    except OSError as exc:
        raise OutputError(
            f"{label}: cannot write in {ancestor}: {exc.strerror or exc}", key="--out"
        ) from None


# ---------------------------------------------------------------------- files of our own
def _hidden_stem(name: str) -> str:
    return f".{name[:HIDDEN_STEM_MAX]}."


def _free_name(parent: Path, prefix: str, suffix: str) -> Path:
    return parent / f"{prefix}{secrets.token_hex(4)}{suffix}"


def make_unique_dir(parent: Path, prefix: str, suffix: str) -> Path:
    """Create a new folder ``parent/<prefix><random><suffix>`` with the umask's mode."""
    for _ in range(100):
        path = _free_name(parent, prefix, suffix)
        try:
            os.mkdir(path, 0o777)
        except FileExistsError:
            continue
        return path
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(parent))  # pragma: no cover


def open_unique_file(parent: Path, prefix: str, suffix: str) -> tuple[int, Path]:
    """Create and open a new file ``parent/<prefix><random><suffix>`` with the umask's mode."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        path = _free_name(parent, prefix, suffix)
        try:
            return os.open(path, flags, 0o666), path
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(parent))  # pragma: no cover


def _make_parents(folder: Path) -> list[Path]:
    """Create the missing folders down to ``folder``; return those this call created."""
    missing = []
    while not os.path.lexists(folder) and folder.parent != folder:
        missing.append(folder)
        folder = folder.parent
    created = []
    for path in reversed(missing):
        try:
            os.mkdir(path, 0o777)
        except FileExistsError:
            continue
        created.append(path)
    return created


def write_marker(folder: Path, info: dict) -> None:
    """Write ``folder``'s marker: ``info``, its sub-folders, the size and SHA-256 of its files."""
    files = {}
    folders = []
    for root, subdirs, names in os.walk(folder):
        folders += [(Path(root) / d).relative_to(folder).as_posix() for d in subdirs]
        for name in names:
            path = Path(root) / name
            rel = path.relative_to(folder).as_posix()
            if rel != MARKER:
                files[rel] = {"size": path.stat().st_size, "sha256": _sha256(path)}
    data = {**info, "folders": sorted(folders), "files": dict(sorted(files.items()))}
    (folder / MARKER).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------- the swap
class Cancelled(Exception):
    """A signal arrived while the swap was being prepared: nothing was replaced."""


@contextlib.contextmanager
def _parent_lock(parent: Path, waiting: Callable[[], bool]) -> Iterator[None]:
    """An exclusive ``flock`` on the parent folder (none where flock is not available)."""
    try:
        import fcntl

        fd = os.open(parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except (ImportError, OSError):  # pragma: no cover - not POSIX, or an unreadable parent
        yield
        return
    try:
        deadline = time.monotonic() + LOCK_TIMEOUT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if waiting():
                    raise Cancelled from None
                if time.monotonic() > deadline:
                    raise OutputError(
                        f"{parent}: another pmp-pin process has held the folder for "
                        f"{LOCK_TIMEOUT_S:.0f} s",
                        key="--out",
                    ) from None
                time.sleep(0.002)
            except OSError:  # pragma: no cover - a filesystem without flock: go on unlocked
                break
        yield
    finally:
        os.close(fd)  # releases the lock


_RENAME_NOREPLACE = 1
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100
_renameat2_fn: Callable | bool | None = False  # False: not looked up yet


def _libc_renameat2():
    global _renameat2_fn
    if _renameat2_fn is False:
        try:
            fn = ctypes.CDLL(None, use_errno=True).renameat2
            fn.argtypes = [
                ctypes.c_int,
                ctypes.c_char_p,
                ctypes.c_int,
                ctypes.c_char_p,
                ctypes.c_uint,
            ]
            fn.restype = ctypes.c_int
            _renameat2_fn = fn
        except (AttributeError, OSError):  # pragma: no cover - not glibc >= 2.28
            _renameat2_fn = None
    return _renameat2_fn


def renameat2(src: Path, dst: Path, flags: int) -> bool:
    """``renameat2(src, dst, flags)``; False where the call or the flag is not supported.

    Raises:
        OSError: for every other failure (``FileExistsError`` for ``RENAME_NOREPLACE``).
    """
    fn = _libc_renameat2()
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(src), None, str(dst))


def _swap(staging: Path, target: Path, *, force: bool, label) -> Path | None:
    """Put ``staging`` at ``target``; return where the replaced ``target`` now is (or None).

    Called with the parent locked and the signals held.
    """
    if not os.path.lexists(target):
        try:
            if renameat2(staging, target, _RENAME_NOREPLACE):
                return None
            if not os.path.lexists(target):
                os.rename(staging, target)
                return None
        except FileExistsError:
            pass
        except OSError as exc:
            if exc.errno != errno.ENOTEMPTY:
                raise
    st = os.lstat(target)
    problem = replace_problem(target, st, force=force)
    if problem:  # a folder appeared, or changed, while the run was planned
        raise OutputError(f"{label} {problem}", key="--out")
    if renameat2(staging, target, _RENAME_EXCHANGE):
        swapped = os.lstat(staging)
        if (swapped.st_dev, swapped.st_ino) != (st.st_dev, st.st_ino):  # not what was checked
            renameat2(staging, target, _RENAME_EXCHANGE)
            raise OutputError(f"{label} changed while it was replaced (try again)", key="--out")
        return staging
    trash = _free_name(target.parent, _hidden_stem(target.name), ".old")
    os.rename(target, trash)
    try:
        os.rename(staging, target)
    except BaseException:
        os.rename(trash, target)  # the old run goes back in place
        raise
    return trash


def _remove_ours(path: Path) -> None:
    """Remove a hidden folder of ours (or the link a forced run replaced)."""
    if os.path.islink(path) or not os.path.isdir(path):
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)
        return
    shutil.rmtree(path, ignore_errors=True)
    if os.path.lexists(path):
        warnings.warn(f"could not delete {path} entirely", RuntimeWarning, stacklevel=3)


class Staging:
    """A hidden folder next to ``out`` where a run is written, then swapped into place.

    Use as a context manager: entering creates the folder (and the missing parent folders),
    leaving the block without :meth:`commit` removes them; a signal while they are created or
    removed is held until that is done, so none is left behind.

    Args:
        out: The output folder.
        force: Replace a folder that is not a run folder (never a protected one).
        protect: Files whose folders may never be replaced (the config being run).
    """

    def __init__(
        self,
        out: str | os.PathLike,
        *,
        force: bool = False,
        protect: Iterable[str | os.PathLike] = (),
    ):
        self.label = out
        self.force = force
        self.target = check_out(out, force=force, protect=protect)
        self._created: list[Path] = []
        self.path: Path | None = None
        self.committed = False

    def __enter__(self) -> Staging:
        try:
            with signals_held():  # a signal here is delivered inside the try: cleaned up
                self._created = _make_parents(self.target.parent)
                self.path = make_unique_dir(
                    self.target.parent, _hidden_stem(self.target.name), ".tmp"
                )
        except OSError as exc:
            self.discard()
            raise OutputError(
                f"{self.label}: cannot create a folder: {exc.strerror or exc}", key="--out"
            ) from None
        except BaseException:
            self.discard()
            raise
        return self

    def __exit__(self, *exc) -> None:
        if not self.committed:
            self.discard()

    def discard(self) -> None:
        """Remove the staging folder and the parent folders created for it (signals held)."""
        with signals_held():
            if self.path is not None:
                _remove_ours(self.path)
            self._remove_parents()

    def _remove_parents(self) -> None:
        for path in reversed(self._created):
            try:
                os.rmdir(path)  # only when empty: someone else may have used it meanwhile
            except OSError:
                break
        self._created = []

    def commit(self, info: dict, on_commit: Callable[[Path], None] | None = None) -> Path:
        """Mark the folder, swap it into place and delete what it replaced.

        Args:
            info: What the marker says besides the files (version, name, config).
            on_commit: Called with the target right after the swap, the signals still held (the
                CLI learns there that an interrupt arriving now is too late to cancel the run).

        Returns:
            The target.

        Raises:
            KeyboardInterrupt: a signal arrived before the swap and its handler did not raise
                (the staging folder is removed, ``out`` untouched).
        """
        staged = self.path
        assert staged is not None  # entered: the staging folder exists
        write_marker(staged, info)
        cancelled = False
        with signals_held() as waiting:
            try:
                if waiting():
                    raise Cancelled
                with _parent_lock(self.target.parent, waiting):
                    if waiting():
                        raise Cancelled
                    try:
                        old = _swap(staged, self.target, force=self.force, label=self.label)
                    except OSError as exc:
                        raise OutputError(
                            f"{self.label}: cannot put the run in place: {exc.strerror or exc}",
                            key="--out",
                        ) from None
                self.committed = True
                if on_commit is not None:
                    on_commit(self.target)
                if old is not None:
                    _remove_ours(old)
            except Cancelled:
                cancelled = True
                _remove_ours(staged)
                self._remove_parents()
                self.committed = True  # nothing left to discard
        if cancelled:  # the held signal's handler did not stop the process
            raise KeyboardInterrupt("interrupted before the run folder was put in place")
        return self.target
