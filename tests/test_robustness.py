"""Robustness: infeasible tasks explained, interrupted runs leave nothing, determinism, untrusted input."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT

from pmp_pin.cli import main
from pmp_pin.config import load_config
from pmp_pin.runner import run

FIG3 = ROOT / "configs" / "paper" / "fig3.yaml"
TALOS = ROOT / "configs" / "humanoids" / "talos_reach.yaml"


def run_quietly(config, out, *overrides) -> int:
    """``pmp-pin run CONFIG --out OUT --no-html --no-plots --quiet --set ...`` in-process."""
    sets = [arg for o in overrides for arg in ("--set", o)]
    return main(
        ["run", str(config), "--out", str(out), "--no-html", "--no-plots", "--quiet", *sets]
    )


@pytest.mark.parametrize(
    ("config", "overrides", "limiting"),
    [
        (FIG3, ["task.offset=[1.5, 0.0]"], "com"),  # far in front: the balance wall holds
        (FIG3, ["task.offset=[0.0, 1.0]"], "rom:shoulder"),  # far above: the shoulder's range
        (FIG3, ["task.offset=[0.0, -1.9]"], "rom:lumbar"),  # to the floor: the trunk's range
        (TALOS, ["variants=null", "task.offset=[1.5, 0.0, 0.0]"], "com"),
        (TALOS, ["variants=null", "task.offset=[0.3, 0.0, -1.0]"], "feet"),  # would lift a foot
    ],
)
def test_infeasible_tasks_complete_balanced_and_say_what_stopped_them(
    config, overrides, limiting, tmp_path
):
    out = tmp_path / "run"
    assert run_quietly(config, out, "adaptation=null", *overrides) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["reached"] is False
    assert m["com_min_margin_m"] >= 0  # a balanced end posture
    assert m["rom_min_margin_rad"] >= 0
    assert m["limiting"] == limiting
    if "foot_max_drift_m" in m and m["foot_max_drift_m"] is not None:
        assert m["foot_max_drift_m"] < 0.5e-3


def test_a_reached_and_dynamically_feasible_task_names_no_limit():
    short = run(load_config(FIG3, ["adaptation=null", "task.offset=[0.1, -0.1]"]), progress=False)
    assert short.metrics["reached"] and short.metrics["dynamically_feasible"]
    assert short.metrics["limiting"] is None


def test_a_reached_task_that_would_tip_the_foot_names_zmp():
    # Fig. 3 with Cvec = 1 arrives, but its CoP leaves the foot (heel at t = 0.27 s, toe at 0.83 s).
    m = run(load_config(FIG3, ["adaptation=null"]), progress=False).metrics
    assert m["reached"] and not m["dynamically_feasible"]
    assert m["limiting"] == "zmp" and m["dynamic_violations"] == ["zmp"]
    assert m["zmp_min_margin_m"] < -0.02


def _interrupt(sig, tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pmp_pin.cli",
            "run",
            str(FIG3),
            "--out",
            str(out),
            "--no-html",
            "--no-plots",
            "--set",
            "integrator.method=euler",  # the reference integrator: ~100 plans of 0.5 s each
            "--set",
            "integrator.dt=1e-4",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    time.sleep(4.0)  # well into the adaptation (the first plan takes ~0.5 s)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=60)
    return proc.returncode, stderr, out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_run_says_so_and_leaves_no_folder(sig, tmp_path):
    code, stderr, out = _interrupt(sig, tmp_path)
    assert code == 130
    assert "interrupted" in stderr and "no output written" in stderr
    assert "Traceback" not in stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no half-written temporary folder either


def test_rerunning_a_config_gives_identical_metrics(tmp_path):
    texts = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        assert run_quietly(FIG3, out, "adaptation.steps=3") == 0
        m = json.loads((out / "metrics.json").read_text())
        m.pop("wall_time_s")
        texts.append(json.dumps(m, sort_keys=True))
    assert texts[0] == texts[1]


def test_configs_are_read_with_a_safe_loader(tmp_path, capsys):
    marker = tmp_path / "executed"
    bad = tmp_path / "evil.yaml"
    bad.write_text(f"name: !!python/object/apply:os.system ['touch {marker}']\n")
    assert main(["validate", str(bad)]) == 2
    assert not marker.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pmp-pin: error:" in err and "python/object" in err
