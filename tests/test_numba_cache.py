"""pmp_pin.numba_cache: a cached kernel loads without numba's target refresh, with the same code."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from pmp_pin.numba_cache import ENV_SWITCH

ROOT = Path(__file__).resolve().parents[1]

PLAN = """
import json, sys
import numpy as np
from pmp_pin.config import load_config
from pmp_pin.runner import run
r = run(load_config("configs/paper/fig3.yaml", ["adaptation=null"]), progress=False)
np.savez(sys.argv[1], q=r.trajectory.q, p_ee=r.trajectory.p_ee, tau=r.torques.tau)
print(json.dumps({"refreshed": "numba.np.arraymath" in sys.modules}))
"""


def _last_line(code, *args, timeout=300, **kwargs) -> str:
    """The last line a fresh ``python -c code args...`` prints (it must exit 0)."""
    done = subprocess.run(
        [sys.executable, "-c", code, *map(str, args)],
        check=True,
        capture_output=True,
        text=True,
        timeout=timeout,
        **kwargs,
    )
    return done.stdout.splitlines()[-1]


def _plan(tmp_path, name, fast):
    env = {**os.environ, ENV_SWITCH: "1" if fast else "0"}
    out = tmp_path / f"{name}.npz"
    last = _last_line(PLAN, out, cwd=ROOT, env=env, timeout=600)
    return np.load(out), json.loads(last)


def test_a_cached_plan_skips_the_refresh_and_gives_the_same_bits(tmp_path):
    _plan(tmp_path, "warm", fast=True)  # fills the cache if this checkout never planned
    fast, fast_info = _plan(tmp_path, "fast", fast=True)
    slow, slow_info = _plan(tmp_path, "slow", fast=False)
    assert not fast_info["refreshed"]  # numba's numpy implementations were never imported
    assert slow_info["refreshed"]  # numba's own path (the switch works)
    for key in ("q", "p_ee", "tau"):
        assert np.array_equal(fast[key], slow[key]), key


KERNEL = """
import numba
from pmp_pin.numba_cache import load_from_cache_first

@load_from_cache_first
@numba.njit(cache=True)
def add_one(x):
    return x + 1
"""

CALL = """
import json, sys
sys.path.insert(0, sys.argv[1])
from kernel import add_one
value = add_one(json.loads(sys.argv[2]))
print(json.dumps({"value": value, "refreshed": "numba.np.arraymath" in sys.modules}))
"""


def test_a_miss_compiles_and_the_next_process_loads_it_without_the_refresh(tmp_path):
    (tmp_path / "kernel.py").write_text(KERNEL)

    def call(arg):
        return json.loads(_last_line(CALL, tmp_path, json.dumps(arg)))

    assert call(1) == {"value": 2, "refreshed": True}  # a new cache: numba compiles
    assert call(1) == {"value": 2, "refreshed": False}  # cached: loaded without the refresh
    assert call(1.5) == {"value": 2.5, "refreshed": True}  # another signature: compiled
    assert call(1.5)["refreshed"] is False


CALLEE = """
from pmp_pin.kernels.jit import jit

@jit
def value():
    return {value}
"""

CALLER = """
import callee
from pmp_pin.kernels.jit import compiled

@compiled(depends_on=(callee,))
def call():
    return callee.value()
"""

RUN_CALLER = """
import sys
sys.path.insert(0, sys.argv[1])
from caller import call
print(call())
"""


def test_a_kernel_is_compiled_again_when_a_module_it_calls_changes(tmp_path):
    # numba keys a cached kernel on its own file only, yet the callee's code is compiled into it:
    # pmp_pin.kernels.dispatch names the modules it calls, and their sources join the key.
    (tmp_path / "caller.py").write_text(CALLER)

    def call_with(value):
        (tmp_path / "callee.py").write_text(CALLEE.format(value=value))
        return int(_last_line(RUN_CALLER, tmp_path).split()[-1])

    assert call_with(1) == 1
    assert any(tmp_path.glob("__pycache__/caller.call-*.nbi"))  # cached
    assert call_with(1) == 1
    assert call_with(2) == 2  # the caller's file unchanged, its cached code not reused


NOTICE = """
import json, sys
sys.path.insert(0, sys.argv[1])
from pmp_pin.numba_cache import set_compile_notice
told = []
set_compile_notice(told.append)
from kernel import add_one
add_one(json.loads(sys.argv[2]))
add_one(json.loads(sys.argv[2]) + 1)  # the same types: compiled already
print(json.dumps(told))
"""


def test_the_compile_notice_is_told_once_and_only_when_numba_compiles(tmp_path):
    from pmp_pin.numba_cache import COMPILE_NOTICE

    (tmp_path / "kernel.py").write_text(KERNEL)

    def told(arg):
        return json.loads(_last_line(NOTICE, tmp_path, json.dumps(arg)))

    assert told(1) == [COMPILE_NOTICE]  # a cold cache: compiled, told once
    assert told(1) == []  # loaded from the cache: nothing to say
    assert told(1.5) == [COMPILE_NOTICE]  # a new signature compiles
