"""How every kernel is compiled: ``numba.njit(cache=True, nogil=True)``, cached code loaded fast.

A kernel's machine code is cached on disk next to its source (:mod:`pmp_pin.numba_cache` loads it
without numba's first-dispatch setup). numba keys that cache on the kernel's own source file only,
yet a kernel that calls kernels of other modules carries their code compiled into its own: edited,
they would leave it stale. Such a kernel names those modules (``depends_on``), and their sources'
digest joins its cache key, so editing any of them compiles it again.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numba

from ..numba_cache import load_from_cache_first


def sources_digest(modules: Sequence[ModuleType]) -> str:
    """SHA-256 of the modules' source files, in the order given."""
    digest = hashlib.sha256()
    for module in modules:
        path = getattr(module, "__file__", None)
        if path is None:  # pragma: no cover - a module without a file (frozen): nothing to key
            continue
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def _key_on(dispatcher: Any, digest: str) -> None:
    """Add ``digest`` to the index key of ``dispatcher``'s disk cache (numba's cache otherwise)."""
    try:
        from numba.core.caching import FunctionCache
    except ImportError:  # pragma: no cover - another numba: its own cache key
        return

    class DependentCache(FunctionCache):
        """numba's cache of one function, keyed on the sources of the kernels it calls too."""

        def _index_key(self, sig, codegen):
            return (*super()._index_key(sig, codegen), digest)

    if isinstance(getattr(dispatcher, "_cache", None), FunctionCache):
        dispatcher._cache = DependentCache(dispatcher.py_func)


def compiled(depends_on: Sequence[ModuleType] = (), **options: Any) -> Callable[[Callable], Any]:
    """A decorator: ``numba.njit(cache=True, nogil=True, **options)``, cached code loaded fast.

    Args:
        depends_on: Modules whose kernels the decorated kernels call (their code is compiled into
            the caller's): their sources join its cache key.
        **options: numba options (``fastmath``, ``inline``).
    """
    njit = numba.njit(cache=True, nogil=True, **options)
    digest = sources_digest(depends_on) if depends_on else None

    def decorate(fn: Callable) -> Any:
        dispatcher = njit(fn)
        if digest is not None:
            _key_on(dispatcher, digest)
        return load_from_cache_first(dispatcher)

    return decorate


jit = compiled()
jit_reassoc = compiled(fastmath={"reassoc", "contract"})
"""For dot-product loops: reassociation lets them vectorise (NaN and inf semantics are kept)."""
