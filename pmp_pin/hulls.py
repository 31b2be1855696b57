"""Convex hulls (SciPy's Qhull), remembered on disk: a warm run imports no ``scipy.spatial``.

Soles, support polygons and contact wrench cones are convex hulls of a few points that a robot
model fixes: the same points in every run. Importing ``scipy.spatial`` costs ~0.2-0.3 s of a
cold process (it brings ``scipy.sparse``, ``scipy.linalg`` and ``scipy.special`` with it), more
than a planar plan. :func:`convex_hull` keeps Qhull's answer for given points in a small file
next to the package's numba cache (``pmp_pin/__pycache__/hulls/``), keyed by the points' bytes
and the SciPy version, and reads it back in later processes: the same float64 arrays, so the
same numbers downstream. A folder that cannot be written, or a file that cannot be read back
(truncated, another format), only means Qhull runs again; at most :data:`MAX_FILES` are kept. ``PMP_PIN_HULL_CACHE=0`` turns the
disk cache off.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ENV_SWITCH = "PMP_PIN_HULL_CACHE"
"""Set to ``0`` to always run Qhull (no file read or written)."""

CACHE_DIR = Path(__file__).resolve().parent / "__pycache__" / "hulls"
"""Where the hulls are kept (next to numba's cache of the kernels)."""

MAX_FILES = 4096
"""Hulls kept on disk at most (~1 kB each); beyond, new hulls are only kept in memory."""

_FORMAT = b"pmp-pin-hull-1"


class HullError(ValueError):
    """The points span no full-dimensional hull (Qhull's ``QhullError``, or too few points)."""


@dataclass(frozen=True)
class Hull:
    """Qhull's answer for a set of points.

    Attributes:
        vertices: Indices of the hull's vertices in the points (counter-clockwise in 2D),
            shape (V,).
        equations: Facet planes ``[normal, offset]`` with ``normal @ x + offset <= 0`` inside,
            shape (F, d + 1).
    """

    vertices: np.ndarray
    equations: np.ndarray


def convex_hull(points: np.ndarray) -> Hull:
    """The convex hull of ``points`` [any unit], shape (N, d), d >= 2 (``scipy.spatial.ConvexHull``).

    Raises:
        HullError: when the points do not span a d-dimensional hull.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise HullError(f"convex hull: points must have shape (N, d >= 2), got {pts.shape}")
    return _remembered(pts.shape[1], pts.tobytes())


@functools.lru_cache(maxsize=256)
def _remembered(dim: int, data: bytes) -> Hull:
    path = _path(dim, data) if _enabled() else None
    if path is not None:
        hull = _read(path)
        if hull is not None:
            return hull
    hull = _qhull(np.frombuffer(data).reshape(-1, dim))
    if path is not None:
        _write(path, hull)
    return hull


def _qhull(pts: np.ndarray) -> Hull:
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError) as exc:
        text = str(exc).strip()
        raise HullError(text.splitlines()[0] if text else "degenerate points") from exc
    vertices = np.ascontiguousarray(hull.vertices, dtype=np.int64)
    equations = np.ascontiguousarray(hull.equations, dtype=np.float64)
    vertices.setflags(write=False)
    equations.setflags(write=False)
    return Hull(vertices, equations)


def _enabled() -> bool:
    return os.environ.get(ENV_SWITCH, "1") not in ("0", "false", "no")


@functools.cache
def _scipy_version() -> str:
    import scipy  # its top level only (numba imports it too): not scipy.spatial

    return str(scipy.__version__)


def _path(dim: int, data: bytes) -> Path:
    digest = hashlib.sha256(b"%s %d %s " % (_FORMAT, dim, _scipy_version().encode()))
    digest.update(data)
    return CACHE_DIR / f"{digest.hexdigest()[:40]}.npy"


def _read(path: Path) -> Hull | None:
    """The hull kept at ``path``, or None (missing, truncated, not ours)."""
    try:
        with open(path, "rb") as f:
            blob = f.read(1 << 20)
    except OSError:
        return None
    try:
        head, rest = blob.split(b"\n", 1)
        magic, *sizes = head.split(b" ")
        n_v, n_f, cols = (int(x) for x in sizes)
        if magic != _FORMAT or len(rest) != 8 * (n_v + n_f * cols) or n_f < 1 or n_v < 1:
            return None
        vertices = np.frombuffer(rest, dtype="<i8", count=n_v).astype(np.int64)
        equations = np.frombuffer(rest, dtype="<f8", offset=8 * n_v).astype(np.float64)
    except ValueError:
        return None
    vertices.setflags(write=False)
    equations = equations.reshape(n_f, cols)
    equations.setflags(write=False)
    return Hull(vertices, equations)


def _count(folder: Path) -> int:
    with os.scandir(folder) as entries:
        return sum(1 for _ in entries)


def _write(path: Path, hull: Hull) -> None:
    """Keep ``hull`` at ``path`` (atomically; silently nothing where the folder is read-only)."""
    n_f, cols = hull.equations.shape
    head = b"%s %d %d %d\n" % (_FORMAT, len(hull.vertices), n_f, cols)
    blob = head + hull.vertices.astype("<i8").tobytes() + hull.equations.astype("<f8").tobytes()
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        if _count(path.parent) >= MAX_FILES:
            return
        with open(tmp, "wb") as f:
            f.write(blob)
        os.replace(tmp, path)
    except OSError:
        with contextlib.suppress(OSError):
            tmp.unlink()
