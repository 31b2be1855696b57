"""Run a YAML task from Python (what ``pmp-pin run`` does), here Talos reaching forward.

Run: ``python examples/run_config.py [CONFIG]`` (default: configs/humanoids/talos_reach.yaml).
"""

import sys
from pathlib import Path

import pmp_pin

ROOT = Path(__file__).resolve().parents[1]
path = sys.argv[1] if len(sys.argv) > 1 else ROOT / "configs" / "humanoids" / "talos_reach.yaml"

config = pmp_pin.load_config(path, ["variants=null"])  # the base task, without its variants
result = pmp_pin.run(config, progress=False)
m = result.metrics
print(
    f"{result.name}: reached={m['reached']}, final error {1000 * m['final_error_m']:.3f} mm, "
    f"feet drift {1000 * (m['foot_max_drift_m'] or 0):.4f} mm, "
    f"CoM margin {1000 * m['com_min_margin_m']:.1f} mm, Q_peak {m['q_peak_nm']:.1f} N m"
)
