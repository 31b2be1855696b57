"""The sweeps of ``docs/results.md``: how often the paper's trends hold, and the closest scenario.

Used by ``tools/make_results.py``:

* ``configs/sweeps/sensitivity.yaml`` sweeps the Fig. 3 reach over the start posture (shoulder x
  elbow), the target direction and the adaptation step size; its table is committed as
  ``docs/data/sensitivity.parquet``.
* The *closest-to-paper* row of that table (the paper's three trends hold and Q_peak before / after
  is nearest 130 -> 43 N m) is written as ``configs/sweeps/closest.yaml``: that scenario with a
  sweep of its neighbourhood (shoulder and elbow +-10 deg, direction +-10 deg) to say how fragile
  it is; its table is ``docs/data/closest.parquet``.

``make_results.py --sweeps`` runs both sweeps (a few minutes on 2 cores) and writes the tables and
``closest.yaml``; without it the page reads the committed tables, so the page and its ``--check``
stay quick. The check re-runs the closest scenario and compares it with its rows, so a table made
by other code is caught.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
SENSITIVITY = ROOT / "configs" / "sweeps" / "sensitivity.yaml"
CLOSEST = ROOT / "configs" / "sweeps" / "closest.yaml"
DATA = ROOT / "docs" / "data"
PAPER_Q = (130.0, 43.0)
"""[N m] Fig. 3 of the paper: Q_peak with the uniform Cvec and after adaptation."""
BIG_REDUCTION = 0.5
"""The paper: "reducing the peak torque by more than 50 %" ..."""
SMALL_CHANGE_DEG = 15.0
"""[deg] ... with "a rather small modification of the kinematics" (at most this joint change)."""
NEIGHBOURHOOD_DEG = (-10.0, -5.0, 0.0, 5.0, 10.0)
"""[deg] offsets of the shoulder, the elbow and the direction around the closest scenario."""
UPPER = ("shoulder", "elbow", "wrist")
LOWER = ("ankle", "knee", "hip")
TRENDS = {
    "shoulder": "shoulder prominent",
    "order": "upper-limb DoFs above lower-limb",
    "reduction": f"reduction >= {100 * BIG_REDUCTION:.0f} % with max joint change <= {SMALL_CHANGE_DEG:.0f} deg",
    "all": "all three",
}
"""The trends of the paper checked on every row, and how the page names them."""


def with_trends(df):
    """The table with ``direction_deg`` and one boolean column per trend (False when a task failed)."""
    out = df.copy()
    out["direction_deg"] = np.round(np.degrees(np.arctan2(out["offset_z"], out["offset_y"])), 6)
    ok = out["status"] == "ok"
    upper = out[[f"cvec_adapted.{g}" for g in UPPER]].min(axis=1)
    lower = out[[f"cvec_adapted.{g}" for g in LOWER]].max(axis=1)
    out["shoulder"] = ok & (out["prominent_dof"] == "shoulder")
    out["order"] = ok & (upper > lower)
    out["reduction"] = (
        ok
        & (out["q_peak_reduction"] >= BIG_REDUCTION)
        & (out["max_joint_change_deg"] <= SMALL_CHANGE_DEG)
    )
    out["all"] = out["shoulder"] & out["order"] & out["reduction"]
    for key in TRENDS:
        out[key] = out[key].fillna(False).astype(bool)
    return out


def closest_index(df) -> int:
    """The row nearest the paper's Fig. 3: most trends holding, then Q_peak nearest 130 -> 43 N m."""
    t = with_trends(df)
    ok = t[t["status"] == "ok"]
    held = ok[["shoulder", "order", "reduction"]].sum(axis=1)
    distance = np.abs(np.log(ok["q_peak_initial_nm"] / PAPER_Q[0])) + np.abs(
        np.log(ok["q_peak_adapted_nm"] / PAPER_Q[1])
    )
    order = np.lexsort((ok["task"].to_numpy(), distance.to_numpy(), -held.to_numpy()))
    return int(ok.iloc[order[0]]["task"])


# ---------------------------------------------------------------------------------- running
def run_sweeps(progress: bool = True) -> None:
    """Run the sensitivity sweep, pick the closest row, write and run its neighbourhood sweep."""
    from pmp_pin.sweeps.driver import run_sweep

    DATA.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix="pmp_results_sweeps."))
    try:
        run = run_sweep(SENSITIVITY, out=tmp / "sensitivity", progress=progress)
        shutil.copyfile(tmp / "sensitivity" / "results.parquet", DATA / "sensitivity.parquet")
        df = run.dataframe()
        write_closest_config(df)
        run_sweep(CLOSEST, out=tmp / "closest", progress=progress)
        shutil.copyfile(tmp / "closest" / "results.parquet", DATA / "closest.parquet")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def closest_overrides(df) -> dict:
    """Key path -> value of the closest row (its posture, step size and target offset)."""
    row = df[df["task"] == closest_index(df)].iloc[0]
    out = {
        k: (row[k].item() if hasattr(row[k], "item") else row[k])
        for k in ("robot.posture.shoulder", "robot.posture.elbow", "adaptation.step_size")
    }
    out["task.offset"] = [float(row["offset_y"]), float(row["offset_z"])]
    return out


def write_closest_config(df) -> Path:
    """``configs/sweeps/closest.yaml``: the closest scenario, and a sweep of its neighbourhood."""
    from pmp_pin.sweeps.spec import set_path

    raw = yaml.safe_load(SENSITIVITY.read_text())
    raw.pop("sweep")
    over = closest_overrides(df)
    for key, value in over.items():
        set_path(raw, key, value)
    raw["name"] = "closest"
    raw["description"] = "The sensitivity sweep's scenario closest to the paper's Fig. 3"
    dy, dz = over["task.offset"]
    angle = round(math.degrees(math.atan2(dz, dy)), 9)
    radius = round(math.hypot(dy, dz), 12)
    shoulder, elbow = over["robot.posture.shoulder"], over["robot.posture.elbow"]
    raw["sweep"] = {
        "grid": {
            "robot.posture.shoulder": [shoulder + d for d in NEIGHBOURHOOD_DEG],
            "robot.posture.elbow": [elbow + d for d in NEIGHBOURHOOD_DEG],
        },
        "targets": {
            "disc": {
                "radius": radius,
                "angles_deg": [angle + NEIGHBOURHOOD_DEG[0], angle + NEIGHBOURHOOD_DEG[-1]],
            },
            "n": [1, len(NEIGHBOURHOOD_DEG)],
        },
    }
    header = (
        "# Generated by `python tools/make_results.py --sweeps` from docs/data/sensitivity.parquet:\n"
        "# the row of configs/sweeps/sensitivity.yaml closest to the paper's Fig. 3, and a sweep of\n"
        f"# its neighbourhood (shoulder, elbow and direction {NEIGHBOURHOOD_DEG[0]:+g} ... "
        f"{NEIGHBOURHOOD_DEG[-1]:+g} deg). Do not edit.\n"
    )
    CLOSEST.write_text(header + yaml.safe_dump(raw, sort_keys=False, default_flow_style=None))
    return CLOSEST


# ---------------------------------------------------------------------------------- reading
@dataclass
class SweepData:
    """The committed tables, with the trends, or why they cannot be used."""

    sensitivity: object = None
    closest: object = None
    problems: list | None = None


def load(check: bool = False) -> SweepData:
    """Read the committed tables and check they are the sweeps of the shipped configs."""
    import pandas as pd

    from pmp_pin.config import load_config
    from pmp_pin.sweeps.spec import expand
    from pmp_pin.sweeps.table import read_table

    data = SweepData(problems=[])
    for name, config in (("sensitivity", SENSITIVITY), ("closest", CLOSEST)):
        path = DATA / f"{name}.parquet"
        if not path.is_file() or not config.is_file():
            data.problems.append(f"{path.relative_to(ROOT)} or {config.relative_to(ROOT)} missing")
            continue
        rows, meta = read_table(path)
        sweep = expand(load_config(config))
        if meta.get("fingerprint") != sweep.fingerprint or len(rows) != len(sweep):
            data.problems.append(
                f"{path.relative_to(ROOT)} is not the sweep of {config.relative_to(ROOT)} "
                f"({len(rows)} rows, fingerprint {meta.get('fingerprint')}; the config: "
                f"{len(sweep)} tasks, {sweep.fingerprint})"
            )
            continue
        setattr(data, name, with_trends(pd.read_parquet(path)))
    if data.sensitivity is not None and data.closest is not None:
        over = closest_overrides(data.sensitivity)
        raw = yaml.safe_load(CLOSEST.read_text())
        given = {
            "robot.posture.shoulder": raw["robot"]["posture"]["shoulder"],
            "robot.posture.elbow": raw["robot"]["posture"]["elbow"],
            "adaptation.step_size": raw["adaptation"]["step_size"],
            "task.offset": raw["task"]["offset"],
        }
        if given != over:
            data.problems.append(
                f"{CLOSEST.relative_to(ROOT)} is not centred on the closest row of the "
                f"sensitivity table ({given} vs {over})"
            )
    return data


def closest_config():
    """The closest scenario as a config of its own (``closest.yaml`` without its sweep)."""
    from pmp_pin.config import from_dict

    raw = yaml.safe_load(CLOSEST.read_text())
    raw.pop("sweep")
    return from_dict(raw, path=CLOSEST)


def stale(data: SweepData, result) -> list[str]:
    """Differences between a fresh run of the closest scenario and its rows in both tables."""
    out = []
    m = result.metrics
    index = closest_index(data.sensitivity)
    for name, df, where in (
        ("sensitivity", data.sensitivity, data.sensitivity["task"] == index),
        ("closest", data.closest, _centre(data.closest)),
    ):
        row = df[where].iloc[0]
        for key in ("q_peak_initial_nm", "q_peak_adapted_nm", "max_joint_change_deg"):
            fresh = m.get(key) if key != "max_joint_change_deg" else _change(result)
            if not math.isclose(float(row[key]), float(fresh), rel_tol=1e-6, abs_tol=1e-9):
                out.append(
                    f"docs/data/{name}.parquet, task {int(row['task'])}: {key} {row[key]:.6g} in "
                    f"the table, {fresh:.6g} now"
                )
    return out


def _change(result) -> float:
    from pmp_pin.sweeps.worker import max_joint_change

    return float(max_joint_change(result))


def _centre(df):
    """The centre row of the neighbourhood table (every offset 0)."""
    c = df[["robot.posture.shoulder", "robot.posture.elbow", "direction_deg"]]
    mid = c.median()
    return (
        (c["robot.posture.shoulder"] == mid.iloc[0])
        & (c["robot.posture.elbow"] == mid.iloc[1])
        & (np.abs(c["direction_deg"] - mid.iloc[2]) < 1e-6)
    )


# ---------------------------------------------------------------------------------- page
def _share(mask) -> str:
    n = len(mask)
    return "-" if n == 0 else f"{int(mask.sum())} / {n} ({100 * mask.mean():.0f} %)"


def sensitivity_lines(data: SweepData, figure: Path | None, docs: Path) -> list[str]:
    """The section of the page on how often the trends hold."""
    t = data.sensitivity
    rel = SENSITIVITY.relative_to(ROOT)
    ok = t["status"] == "ok"
    lines = [
        "## How often the paper's trends hold: a sensitivity study",
        "",
        "The paper's trends depend on a start posture and target directions its text never gives. "
        f"`{rel}` sweeps the Fig. 3 reach (0.43 m in 1 s, no load, 15 adaptation steps) over the "
        "start posture (shoulder x elbow), the target direction and the adaptation step size; "
        "every other key is Fig. 3's. Table: `docs/data/sensitivity.parquet` (one row per task; "
        "`make_results.py --sweeps` runs it again). Each row is checked for the three trends: "
        "the shoulder is the prominent DoF (largest adapted Cvec); every upper-limb DoF (shoulder, "
        "elbow, wrist) is more compliant than every lower-limb DoF (ankle, knee, hip); Q_peak "
        f"falls by at least {100 * BIG_REDUCTION:.0f} % while no joint angle differs by more than "
        f"{SMALL_CHANGE_DEG:.0f} deg between the two plans (the paper's \"rather small modification "
        'of the kinematics").',
        "",
        f"{int(ok.sum())} of {len(t)} tasks ran ({len(t) - int(ok.sum())} failed"
        + (
            ": " + "; ".join(sorted(set(t.loc[~ok, "status"].str.slice(0, 80))))
            if (~ok).any()
            else ""
        )
        + "); a failed task counts as a trend not holding.",
        "",
        "| swept | value | tasks | " + " | ".join(TRENDS.values()) + " |",
        "|---|---|---|" + "---|" * len(TRENDS),
    ]
    lines.append(
        "| all | | " + str(len(t)) + " | " + " | ".join(_share(t[k]) for k in TRENDS) + " |"
    )
    for col, label, unit in (
        ("robot.posture.shoulder", "shoulder (start)", "deg"),
        ("robot.posture.elbow", "elbow (start)", "deg"),
        ("direction_deg", "direction", "deg"),
        ("adaptation.step_size", "step size", ""),
    ):
        for value in sorted(t[col].unique()):
            part = t[t[col] == value]
            lines.append(
                f"| {label} | {value:g}{(' ' + unit) if unit else ''} | {len(part)} | "
                + " | ".join(_share(part[k]) for k in TRENDS)
                + " |"
            )
    counts = t.loc[ok, "prominent_dof"].fillna("none").value_counts()
    lines += [
        "",
        "Prominent DoF of the adapted Cvec: "
        + ", ".join(f"{k} {int(v)}" for k, v in counts.items())
        + f" (of {int(ok.sum())} tasks that ran).",
        "",
    ]
    if figure is not None:
        lines += [
            f"![sensitivity]({figure.relative_to(docs).as_posix()})",
            "",
            "*Share of the tasks where each trend holds, against each swept parameter (over all "
            "values of the others).*",
            "",
        ]
    return lines


def sensitivity_figure(t, path: Path) -> Path:
    """Share of tasks where each trend holds, against each swept parameter."""
    import matplotlib
    from matplotlib.figure import Figure

    from pmp_pin.plots import _STYLE, _save

    cols = [
        ("robot.posture.shoulder", "start shoulder angle [deg]"),
        ("robot.posture.elbow", "start elbow angle [deg]"),
        ("direction_deg", "target direction [deg] (0 forward, -90 down)"),
        ("adaptation.step_size", "adaptation step size [log C]"),
    ]
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(14, 3.6), layout="constrained")
        axs = fig.subplots(1, len(cols), sharey=True)
        for ax, (col, label) in zip(axs, cols, strict=True):
            values = sorted(t[col].unique())
            for key, name in TRENDS.items():
                share = [100 * t.loc[t[col] == v, key].mean() for v in values]
                style = "k-o" if key == "all" else "-o"
                ax.plot(values, share, style, ms=4, label=name)
            ax.set_xlabel(label)
            ax.set_ylim(-3, 103)
        axs[0].set_ylabel("tasks where the trend holds [%]")
        handles, labels = axs[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncol=4, frameon=False)
        fig.suptitle(f"Sensitivity of the paper's trends: {len(t)} adapted Fig. 3 reaches")
        path.parent.mkdir(parents=True, exist_ok=True)
        return _save(fig, path)


def fragility_figure(c, path: Path) -> Path:
    """How many trends hold around the closest scenario: shoulder x elbow per direction."""
    import matplotlib
    from matplotlib.figure import Figure

    from pmp_pin.plots import _STYLE, _save

    count = c[["shoulder", "order", "reduction"]].sum(axis=1)
    dirs = sorted(c["direction_deg"].unique())
    sh = sorted(c["robot.posture.shoulder"].unique())
    el = sorted(c["robot.posture.elbow"].unique())
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(3.0 * len(dirs) + 1.0, 3.4), layout="constrained")
        axs = fig.subplots(1, len(dirs), sharey=True)
        art = None
        for ax, d in zip(axs, dirs, strict=True):
            img = np.full((len(el), len(sh)), np.nan)
            part = c["direction_deg"] == d
            for _, row in c[part].iterrows():
                i = el.index(row["robot.posture.elbow"])
                j = sh.index(row["robot.posture.shoulder"])
                img[i, j] = count[row.name]
            art = ax.imshow(img, origin="lower", cmap="RdYlGn", vmin=0, vmax=3)
            ax.set_xticks(range(len(sh)), [f"{v:g}" for v in sh])
            ax.set_yticks(range(len(el)), [f"{v:g}" for v in el])
            ax.set_title(f"direction {d:.1f} deg")
            ax.set_xlabel("start shoulder [deg]")
            ax.grid(False)
        axs[0].set_ylabel("start elbow [deg]")
        fig.colorbar(art, ax=axs, label="trends holding (of 3)", ticks=[0, 1, 2, 3])
        fig.suptitle("Around the closest-to-paper scenario: how many of the three trends hold")
        path.parent.mkdir(parents=True, exist_ok=True)
        return _save(fig, path)
