"""Convex hulls remembered on disk: Qhull's exact answer back, a warm run without scipy.spatial."""

import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from scipy.spatial import ConvexHull

from pmp_pin import hulls
from pmp_pin.hulls import HullError, convex_hull


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "hulls"
    monkeypatch.setattr(hulls, "CACHE_DIR", folder)
    monkeypatch.delenv(hulls.ENV_SWITCH, raising=False)
    hulls._remembered.cache_clear()
    yield folder
    hulls._remembered.cache_clear()


def _forget(monkeypatch):
    """Empty the in-memory cache and make Qhull unavailable: only the disk can answer."""
    hulls._remembered.cache_clear()

    def no_qhull(pts):
        raise AssertionError("Qhull ran although the hull was on disk")

    monkeypatch.setattr(hulls, "_qhull", no_qhull)


@pytest.mark.parametrize("dim", [2, 3, 6])
def test_the_hull_is_qhulls_bit_for_bit_computed_and_read_back(dim, cache, monkeypatch):
    pts = np.random.default_rng(dim).normal(size=(40, dim))
    ref = ConvexHull(pts)
    fresh = convex_hull(pts)
    assert np.array_equal(fresh.vertices, ref.vertices)
    assert np.array_equal(fresh.equations, ref.equations)
    assert len(list(cache.iterdir())) == 1
    _forget(monkeypatch)
    again = convex_hull(pts.copy())
    assert np.array_equal(again.vertices, ref.vertices)
    assert np.array_equal(again.equations, ref.equations)  # exact: the stored float64s
    assert not again.equations.flags.writeable


def test_a_2d_hull_lists_its_vertices_counter_clockwise(cache):
    square = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.5], [1.0, 1.0], [0.0, 1.0]])
    ring = square[convex_hull(square).vertices]
    area2 = np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])
    assert area2 == pytest.approx(2.0)  # twice the unit square's area, positive: CCW
    assert len(ring) == 4  # the inner point is not a vertex


@pytest.mark.parametrize(
    "damage", [b"", b"pmp-pin-hull-1 3 4 3\n" + b"\0" * 10, b"not a hull\n", b"x" * 64]
)
def test_a_damaged_file_only_means_qhull_runs_again(damage, cache):
    pts = np.random.default_rng(7).normal(size=(12, 2))
    convex_hull(pts)
    (path,) = cache.iterdir()
    path.write_bytes(damage)
    hulls._remembered.cache_clear()
    again = convex_hull(pts)
    assert np.array_equal(again.equations, ConvexHull(pts).equations)
    assert path.read_bytes() != damage  # rewritten


def test_no_file_when_switched_off_or_the_folder_is_full_or_read_only(cache, monkeypatch):
    rng = np.random.default_rng(3)
    monkeypatch.setenv(hulls.ENV_SWITCH, "0")
    convex_hull(rng.normal(size=(9, 2)))
    assert not cache.exists()
    monkeypatch.delenv(hulls.ENV_SWITCH)
    monkeypatch.setattr(hulls, "MAX_FILES", 2)
    for _ in range(4):
        convex_hull(rng.normal(size=(9, 2)))
    assert len(list(cache.iterdir())) == 2
    blocker = cache.parent / "file"
    blocker.write_text("a file, not a folder")
    monkeypatch.setattr(hulls, "CACHE_DIR", blocker / "hulls")  # cannot be created
    pts = rng.normal(size=(9, 2))
    assert np.array_equal(convex_hull(pts).equations, ConvexHull(pts).equations)


@pytest.mark.parametrize(
    "points",
    [
        [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]],  # collinear
        [[0.0, 0.0], [1.0, 0.0]],  # too few
        [0.0, 1.0, 2.0],  # not (N, d)
    ],
)
def test_points_without_area_raise_hull_error(points, cache):
    with pytest.raises(HullError):
        convex_hull(np.asarray(points, dtype=float))
    assert not cache.exists() or not list(cache.iterdir())


def test_a_warm_planar_run_imports_no_scipy_spatial(tmp_path):
    """The cold-start path: the planar reach's sole and contact cone come from the disk."""
    code = (
        "import sys\n"
        "from pmp_pin.cli import console\n"
        f"sys.argv = ['pmp-pin', 'run', {str(ROOT / 'configs/paper/fig3.yaml')!r}, '--no-html',"
        f" '--no-plots', '--set', 'adaptation=null', '--out', {str(tmp_path / 'run')!r},"
        " '--force', '--quiet']\n"
        "try:\n    console()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "print('scipy.spatial' in sys.modules)\n"
    )
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
        for _ in range(2)
    ]
    for r in runs:
        assert r.returncode == 0, r.stderr
    assert runs[1].stdout.strip().splitlines()[-1] == "False"
