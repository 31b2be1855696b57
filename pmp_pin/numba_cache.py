"""Cached kernels without numba's first-dispatch setup: the cold start of a run.

A numba dispatcher that meets a new argument type calls ``_compile_for_args``, which, even when the
machine code is in the on-disk cache, first *refreshes* the whole CPU target: it imports numba's
numpy, random, typed-container and linear-algebra implementations (and, through them, SciPy) and
installs their registries. On a 2-core machine that is ~0.4 s of CPU per process, more than the
rest of a planar reach; a kernel loaded from the cache needs none of it (only the NRT, which is
initialised here).

:func:`load_from_cache_first` gives a dispatcher a first-call path that looks the argument types
up in its cache and, on a hit, installs the cached overload the way ``Dispatcher.compile`` does
after a cache hit, minus the refresh: the same machine code, so the same numbers. Anything else
(a cache miss, a stale cache, an unexpected numba) takes numba's own path, which compiles and
refreshes as before. ``PMP_PIN_NUMBA_FAST_CACHE=0`` turns it off.

This relies on a few numba internals (``Dispatcher._cache``, ``_load_overload``, ``add_overload``,
``insert_user_function``, the NRT's ``rtsys``); they are looked up once and their absence only
disables the fast path (tested on numba 0.60-0.68).
"""

from __future__ import annotations

import os
from typing import Any

ENV_SWITCH = "PMP_PIN_NUMBA_FAST_CACHE"
"""Set to ``0`` to always take numba's own first-dispatch path."""

COMPILE_NOTICE = "compiling numerical kernels (first run only, ~30 s)"
"""What :func:`set_compile_notice`'s callback is told when a kernel is not in the cache."""

_notice: list[Any] = [None]
"""The callback told once per process that numba compiles (the cache missed), or None."""


def set_compile_notice(callback: Any) -> None:
    """Call ``callback(COMPILE_NOTICE)`` once, the first time a kernel misses the disk cache.

    Only a real compilation calls it (a cold cache: a new checkout, a new numba or CPU); a kernel
    loaded from the cache does not. ``None`` removes the callback. With the fast path off
    (``PMP_PIN_NUMBA_FAST_CACHE=0``) nothing is told.
    """
    _notice[0] = callback


def _tell() -> None:
    callback, _notice[0] = _notice[0], None  # once
    if callback is not None:
        callback(COMPILE_NOTICE)


def _enabled() -> bool:
    return os.environ.get(ENV_SWITCH, "1") not in ("0", "false", "no")


def load_from_cache_first(dispatcher: Any) -> Any:
    """Give ``dispatcher`` a first-call path through its disk cache; returns the dispatcher.

    Args:
        dispatcher: A numba ``Dispatcher`` built with ``cache=True``.

    Returns:
        The same dispatcher (numba's behaviour is unchanged on a cache miss).
    """
    if not _enabled():
        return dispatcher
    try:
        from numba.core.compiler_lock import global_compiler_lock
        from numba.core.dispatcher import OmittedArg
        from numba.core.runtime import nrt

        numba_compile = dispatcher._compile_for_args
        cache = dispatcher._cache
        load = cache._load_overload
        context = dispatcher.targetctx
        typeof = dispatcher.typeof_pyval
        add = dispatcher.add_overload
        insert = context.insert_user_function
    except (ImportError, AttributeError):  # another numba: its own path only
        return dispatcher

    def compile_for_args(*args, **kws):
        if kws or any(isinstance(a, OmittedArg) for a in args):
            return numba_compile(*args, **kws)
        miss = False  # the cache had no code for these types: numba compiles
        try:
            with global_compiler_lock:
                signature = tuple(typeof(a) for a in args)
                existing = dispatcher.overloads.get(signature)
                if existing is not None:
                    return existing.entry_point
                nrt.rtsys.initialize(context)  # what the refresh did first; idempotent
                compiled = load(signature, context)
                miss = compiled is None
                if compiled is None or compiled.objectmode:
                    compiled = None
                else:
                    insert(compiled.entry_point, compiled.fndesc, [compiled.library])
                    add(compiled)
        except Exception:  # anything unexpected: numba's own path decides
            compiled = None
        if compiled is None:
            if miss:
                _tell()
            return numba_compile(*args, **kws)
        return compiled.entry_point

    dispatcher._compile_for_args = compile_for_args
    return dispatcher
