"""The integration grid's defaults: the methods, their steps, the samples, the relaxation's schedule.

A module without imports, so that reading a config (``pmp-pin validate``, ``inspect``) checks a
run's length without loading the compiled kernels that :mod:`pmp_pin.integrator` needs.
"""

METHODS = ("implicit", "euler", "rk4")
"""Available integration methods; the first is the default."""

DEFAULT_DT = {"implicit": 5.0e-3, "euler": 1.0e-4, "rk4": 1.0e-4}
"""Default step [s] per method (the explicit ones at the paper's 0.1 ms)."""

DEFAULT_RECORD_DT = 1.0e-2
"""[s] default sample spacing: Q_peak within 0.5 % of the 5 ms samples' on the paper and Talos
scenarios (the derivatives always come from the integration steps themselves)."""

RELAX_DT = 1.0e-3
"""[s] first step of the (linearly-implicit) relaxation of the start posture; each next step is
``RELAX_GROWTH`` times longer."""
RELAX_GROWTH = 2.0
"""Growth factor of the relaxation's steps."""
RELAX_MAX_TIME = 2.0
"""[s] longest relaxation (flow time): a joint released from a wall then drifts at ~ D / 2 s."""
SETTLE_TIME = 5.0e-3
"""[s] final relaxation with the run's own integrator (at least 5 of its steps)."""
