"""Sweeps (``pmp-pin sweep``, ``pmp_pin.sweep``): tasks, validation, executors, table, resume.

The sweeps are small planar ones (0.3 s reaches, a few adapted with 2 steps) so every executor,
the interrupt and the resume stay quick.
"""

import itertools
import math
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import PLANAR_URDF, ROOT, STANDING

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

import pmp_pin  # noqa: E402
from pmp_pin.cli import main  # noqa: E402
from pmp_pin.config import from_dict, load_config  # noqa: E402
from pmp_pin.runner import run_scenario  # noqa: E402
from pmp_pin.scenario import build_scenario  # noqa: E402
from pmp_pin.sweeps import driver, figures, spec  # noqa: E402
from pmp_pin.sweeps.executors import Executor, WorkerLost  # noqa: E402
from pmp_pin.sweeps.table import read_results, read_table, timing_columns  # noqa: E402

BIN = Path(sys.executable).parent


def write_config(tmp_path: Path, sweep: dict, name: str = "sw", **sections) -> Path:
    data = {
        "name": name,
        "robot": {
            "urdf": str(PLANAR_URDF),
            "end_effector": "hand_tip",
            "task_axes": ["y", "z"],
            "posture": dict(STANDING),
        },
        "support": {"com_interval": [-0.05, 0.25], "com_frame": "pelvis_center"},
        "task": {"offset": [0.1, -0.1], "duration": 0.3},
        **sections,
        "sweep": sweep,
    }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


SMALL = {
    "targets": {"box": [[-0.1, -0.2], [0.2, 0.1]], "n": [2, 2]},
    "grid": {"task.duration": [0.3, 0.5], "adaptation": [None, {"steps": 2}]},
}
"""4 targets x 2 durations x (plain, adapted with 2 steps): 16 tasks."""


def comparable(df):
    return df.drop(columns=timing_columns(df.columns))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = write_config(tmp_path_factory.mktemp("small"), SMALL)
    return path, pmp_pin.sweep(path, executor="serial")


# ---------------------------------------------------------------------------------- tasks
def test_tasks_cross_grid_and_targets_in_order(small):
    path, df = small
    sweep = spec.expand(load_config(path))
    ys, zs = np.linspace(-0.1, 0.2, 2), np.linspace(-0.2, 0.1, 2)
    expected = [
        (d, a, y, z)
        for d, a in itertools.product([0.3, 0.5], [None, {"steps": 2}])
        for y, z in itertools.product(ys, zs)
    ]
    got = [(t.values["task.duration"], t.values["adaptation"], *t.offset) for t in sweep.tasks]
    assert got == expected
    assert sweep.columns == ["task.duration", "adaptation", "offset_y", "offset_z"]
    assert list(df.columns[:6]) == ["task", *sweep.columns, "status"]
    assert df["task"].tolist() == list(range(16))
    assert df["adaptation"].isna().tolist()[:8] == [True] * 4 + [False] * 4
    assert df["adaptation"].tolist()[4:8] == ['{"steps": 2}'] * 4


def test_box_and_disc_targets():
    box = spec.TargetsSpec(box=([-0.1, 0.0], [0.2, 0.3]), n=[4, 3])
    pts = spec.target_offsets(box, 2, "f")
    assert pts.shape == (12, 2)
    assert np.array_equal(pts[:3, 1], np.linspace(0.0, 0.3, 3))  # the last axis varies fastest
    disc = spec.TargetsSpec(
        disc={"radius": 0.3, "inner_radius": 0.1, "angles_deg": [-90, 0]}, n=[2, 4]
    )
    pts = spec.target_offsets(disc, 2, "f")
    r, a = np.hypot(*pts.T), np.degrees(np.arctan2(pts[:, 1], pts[:, 0]))
    assert np.allclose(r, [0.1] * 4 + [0.3] * 4, atol=1e-15)
    assert np.allclose(a, [-90, -60, -30, 0] * 2, atol=1e-12)
    # random over the annulus: inside it, uniform in area (half the area below r_mid)
    rand = spec.TargetsSpec(disc={"radius": 0.3, "inner_radius": 0.1}, random=4000, seed=3)
    pts = spec.target_offsets(rand, 2, "f")
    r = np.hypot(*pts.T)
    assert r.min() >= 0.1 and r.max() <= 0.3
    r_mid = math.sqrt((0.1**2 + 0.3**2) / 2)
    assert abs(np.mean(r < r_mid) - 0.5) < 0.03  # 4 sigma of 4000 samples
    ball = spec.target_offsets(spec.TargetsSpec(disc={"radius": 0.2}, random=4000, seed=1), 3, "f")
    r = np.linalg.norm(ball, axis=1)
    assert r.max() <= 0.2 and abs(np.mean(r < 0.2 / 2 ** (1 / 3)) - 0.5) < 0.03
    assert np.array_equal(
        ball,
        spec.target_offsets(spec.TargetsSpec(disc={"radius": 0.2}, random=4000, seed=1), 3, "f"),
    )


def test_random_samples_are_seeded_and_in_range():
    rs = spec.RandomSpec(n=50, seed=4, ranges={"task.load": (0, 40), "task.duration": (0.5, 1)})
    a, b = spec.random_values(rs), spec.random_values(rs)
    assert a == b and len(a) == 50
    loads = [s["task.load"] for s in a]
    assert min(loads) >= 0 and max(loads) <= 40 and np.std(loads) > 5
    other = spec.random_values(rs.model_copy(update={"seed": 5}))
    assert other != a


BAD = [
    ({"grid": {"task.duraton": [1.0]}}, "sweep.grid.task.duraton", "did you mean 'duration'"),
    ({"grid": {"task.duration": [0.3, -1]}}, "sweep.grid.task.duration", "must be > 0 s, got -1"),
    ({"grid": {"robot.posture.shouldr": [1]}}, "sweep.grid.robot.posture.shouldr", "shoulder"),
    ({"random": {"n": 3, "ranges": {"task.lod": [0, 4]}}}, "sweep.random.ranges.task.lod", "load"),
    (
        {"targets": {"box": [[0, 0, 0], [1, 1, 1]], "n": 2}},
        "sweep.targets.box",
        "needs 2 values per corner",
    ),
    (
        {"targets": {"box": [[0, 0], [1, 1]], "n": 2}, "grid": {"task.offset": [[0, 0]]}},
        "sweep.grid.task.offset",
        "conflicts with sweep.targets",
    ),
    ({"grid": {"name": ["a"]}}, "sweep.grid.name", "cannot sweep 'name'"),
    ({"grdi": {"task.load": [1]}}, "sweep.grdi", "did you mean 'grid'"),
    ({"targets": {"box": [[0, 0], [1, 1]]}}, "sweep.targets", "exactly one of 'n'"),
]


@pytest.mark.parametrize(("block", "key", "fragment"), BAD, ids=[b[1] for b in BAD])
def test_a_bad_sweep_fails_at_once_naming_the_key(block, key, fragment, tmp_path, capsys):
    path = write_config(tmp_path, block)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert err.startswith(f"pmp-pin: error: {path}: {key}: "), err
    assert fragment in err
    assert not out.exists()


def test_validate_checks_the_sweep(tmp_path, capsys):
    path = write_config(tmp_path, SMALL)
    assert main(["validate", str(path)]) == 0
    assert "sweep of 16 tasks ok" in capsys.readouterr().out


def test_without_the_extra_the_command_says_what_to_install(tmp_path, capsys, monkeypatch):
    import pmp_pin.sweeps

    monkeypatch.setattr(pmp_pin.sweeps, "missing_dependencies", lambda dask=False: ["pyarrow"])
    assert main(["sweep", str(write_config(tmp_path, SMALL))]) == 2
    err = capsys.readouterr().err
    assert "needs pyarrow" in err and 'pip install "pmp-pin[sweep]"' in err


# ---------------------------------------------------------------------------------- rows
def test_a_row_is_the_run_of_its_task(small):
    """Each row holds exactly the metrics of its task planned alone in this process."""
    path, df = small
    config = load_config(path)
    sweep = spec.expand(config)
    for index in (0, 7, 13):
        task = sweep.tasks[index]
        raw = sweep.raw(task)
        result = run_scenario(build_scenario(from_dict(raw, path=path)), progress=False)
        row = df.iloc[index]
        assert row["status"] == "ok"
        for key in ("q_peak_nm", "final_error_m", "path_max_deviation_m", "com_min_margin_m"):
            assert row[key] == result.metrics[key], key
        # the goal is the offset from where the hand is at the Go signal (relaxed: the drift
        # the relaxation leaves keeps it up to ~60 um from where it started)
        assert row["distance_m"] == pytest.approx(math.hypot(*task.offset), abs=1e-4)
        if task.values["adaptation"] is not None:
            assert row["q_peak_adapted_nm"] == result.metrics["q_peak_adapted_nm"]
            assert row["q_peak_adapted_nm"] < row["q_peak_initial_nm"]
            cvec = [row[f"cvec_adapted.{g}"] for g in result.adaptation.groups]
            assert max(cvec) == 1.0
            assert row["prominent_dof"] == result.adaptation.groups[int(np.argmax(cvec))]
            assert 0 < row["max_joint_change_deg"] < 90
        else:
            assert pd.isna(row["q_peak_initial_nm"])


def test_a_failing_task_is_a_row_and_the_sweep_goes_on(tmp_path):
    path = write_config(
        tmp_path, {"grid": {"integrator.method": ["implicit", "euler"]}}, integrator={"dt": 0.005}
    )
    df = pmp_pin.sweep(path, executor="serial")
    assert df["status"].tolist()[0] == "ok"
    assert "diverged" in df["status"].tolist()[1] and "integrator.dt" in df["status"].tolist()[1]
    assert pd.isna(df["q_peak_nm"].iloc[1]) and df["q_peak_nm"].iloc[0] > 0


class _Batch:
    def __init__(self, tasks):
        self.tasks = list(tasks)


class _Crashing(Executor):
    """Runs nothing: rows of fake metrics, and a worker that dies whenever task 5 is in a batch."""

    name = "crashing"
    workers = 2

    def __init__(self):
        self.restarts = 0

    def submit(self, job, tasks):
        return _Batch(tasks)

    def wait(self, handles, timeout):
        return list(handles)

    def result(self, handle):
        if any(t.index == 5 for t in handle.tasks):
            raise WorkerLost("killed")
        return [
            {"status": "ok", "q_peak_nm": float(t.index), "_seconds": 1e-3} for t in handle.tasks
        ]

    def restart(self):
        self.restarts += 1


def test_a_task_that_kills_its_worker_is_a_row_and_the_others_run(tmp_path):
    path = write_config(tmp_path, {"targets": {"box": [[0, 0], [0.1, 0.1]], "n": [4, 5]}})
    ex = _Crashing()
    run = driver.run_sweep(path, executor=ex)
    assert [r["task"] for r in run.rows] == list(range(20))
    assert "worker process died" in run.rows[5]["status"]
    others = [r for r in run.rows if r["task"] != 5]
    assert all(r["status"] == "ok" and r["q_peak_nm"] == r["task"] for r in others)
    assert ex.restarts == 2  # once in a batch, once alone


# ---------------------------------------------------------------------------------- long sweeps
def test_the_cli_writes_table_summary_and_figures(small, tmp_path, capsys):
    path, reference = small
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2"]) == 0
    assert "16 tasks (16 run now, 0 failed)" in capsys.readouterr().out
    _, meta = read_table(out / "results.parquet")
    assert meta["total"] == 16 and meta["parameters"][:2] == ["task.duration", "adaptation"]
    summary = (out / "summary.md").read_text()
    assert "16 of 16 tasks done" in summary and "**16 ok**, **0 failed**" in summary
    assert "## Prominent DoF of the adapted Cvec" in summary
    names = sorted(p.name for p in (out / "figures").iterdir())
    assert names == ["parameters.png", "prominent.png", "workspace.png"]
    assert (out / "config.yaml").is_file()
    # a second run refuses to overwrite; --resume completes nothing and keeps the table
    assert main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert main(["sweep", str(path), "--out", str(out), "--quiet", "--resume"]) == 0
    pd.testing.assert_frame_equal(comparable(read_results(out)), comparable(reference))
    other = write_config(tmp_path, {**SMALL, "grid": {"task.duration": [0.4]}}, name="other")
    assert main(["sweep", str(other), "--out", str(out), "--quiet", "--resume"]) == 2
    assert "written by another sweep" in capsys.readouterr().err


ONE_WORKER = ["--workers", "1", "--no-plots"]
LONG = {"targets": {"box": [[-0.1, -0.2], [0.2, 0.1]], "n": [20, 20]}}
"""400 quick tasks: on one worker, the first rows come well before the end."""


def test_an_interrupted_sweep_keeps_its_rows_and_resumes(tmp_path, capsys):
    path = write_config(tmp_path, LONG, name="long")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pmp_pin.cli", "sweep", str(path), "--out", str(out), *ONE_WORKER],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, PYTHONUNBUFFERED="1"),
    )
    first = proc.stderr.readline()  # the progress line of the first rows
    assert first.startswith("long: ") and "/400 tasks" in first, first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, first + err
    assert "Traceback" not in err and "interrupted (SIGINT); kept" in err
    rows, _ = read_table(out / "results.parquet")
    tasks = [r["task"] for r in rows]
    assert 0 < len(rows) < 400 and tasks == sorted(set(tasks))
    assert all(r["status"] == "ok" and r["q_peak_nm"] > 0 for r in rows)
    assert f"{len(rows)} of 400 tasks done (interrupted" in (out / "summary.md").read_text()
    assert not list(out.glob(".*.tmp"))
    assert main(["sweep", str(path), "--out", str(out), "--resume", "--workers", "1"]) == 0
    assert f"({400 - len(rows)} run now, 0 failed)" in capsys.readouterr().out
    reference = pmp_pin.sweep(path, executor="serial")
    pd.testing.assert_frame_equal(
        comparable(read_results(out)), comparable(reference), check_exact=True
    )


# ---------------------------------------------------------------------------------- figures
def test_the_map_colours_by_the_feasibility_metrics_when_the_table_has_them(small):
    path, df = small
    meta = {"name": "t", "parameters": spec.expand(load_config(path)).columns, "axes": ["y", "z"]}
    assert {"zmp_min_margin_m", "dynamically_feasible"} <= set(df.columns)  # every scalar metric
    bare = df.drop(columns=["zmp_min_margin_m", "dynamically_feasible"])  # a table without them
    titles = [ax.get_title() for ax in figures.workspace_figure(bare, meta).axes if ax.get_title()]
    assert titles == [
        "share of the tasks that reached",
        "Q_peak [N m] (median)",
        "CoM margin [mm] (smallest)",
    ]
    more = bare.assign(zmp_min_margin_m=0.01, dynamically_feasible=df["task"] % 2 == 0)
    titles = [ax.get_title() for ax in figures.workspace_figure(more, meta).axes if ax.get_title()]
    assert titles[2:] == ["ZMP margin [mm] (smallest)", "share dynamically feasible"]
    assert figures.prominent_figure(df, meta) is not None
    assert figures.parameters_figure(df, meta) is not None


# ---------------------------------------------------------------------------------- executors
# Last in the file: a Dask client leaves threads in this process, after which a local pool spawns
# its workers (slower) instead of forking them.
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster():
    """A real scheduler and two single-threaded workers, as processes on 127.0.0.1."""
    pytest.importorskip("distributed")
    port = _free_port()
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs = [
        subprocess.Popen(
            [
                BIN / "dask",
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                "--no-dashboard",
            ],
            **quiet,
        )
    ]
    address = f"tcp://127.0.0.1:{port}"
    worker = [BIN / "dask", "worker", address, "--nworkers", "1", "--nthreads", "1"]
    procs += [subprocess.Popen([*worker, "--no-dashboard"], **quiet) for _ in range(2)]
    from distributed import Client

    try:
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_executors_give_bit_identical_tables(executor, small):
    if executor == "dask":
        pytest.importorskip("distributed")
    path, reference = small
    df = pmp_pin.sweep(path, executor=executor, workers=2)
    pd.testing.assert_frame_equal(comparable(df), comparable(reference), check_exact=True)


def test_a_dask_scheduler_with_two_workers_gives_the_same_table(dask_cluster, small, tmp_path):
    path, reference = small
    out = tmp_path / "out"
    assert (
        main(["sweep", str(path), "--scheduler", dask_cluster, "--out", str(out), "--quiet"]) == 0
    )
    df = read_results(out)
    pd.testing.assert_frame_equal(comparable(df), comparable(reference), check_exact=True)
