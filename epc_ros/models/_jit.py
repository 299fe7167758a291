"""``kernel``: numba's ``njit(cache=True)``, plus a guard against stale caches.

numba keys a cached function on its own bytecode and its own file's time stamp, not on the
functions it calls: after an edit of ``orifice.py``, a cached ``m1_rhs`` (in ``m1.py``)
would still run the old orifice code. :func:`refresh_cache` therefore fingerprints the
sources of every file that defines a registered kernel and flushes all their caches when
that fingerprint changes. It runs when ``epc_ros.models`` and ``epc_ros.simulation.solver``
are imported, before any kernel is called.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit

_REGISTRY: list = []


def kernel(fn):
    """Compile ``fn`` with ``njit(cache=True)`` and register it for :func:`refresh_cache`."""
    dispatcher = njit(cache=True, error_model="numpy")(fn)
    _REGISTRY.append(dispatcher)
    return dispatcher


def refresh_cache() -> None:
    """Flush the numba caches of all registered kernels if any of their source files changed."""
    cached = [d for d in _REGISTRY if getattr(d, "_cache", None) is not None and hasattr(d._cache, "flush")]
    if not cached:
        return  # NUMBA_DISABLE_JIT: plain Python functions
    files = sorted({d.py_func.__code__.co_filename for d in cached})
    digest = hashlib.sha256()
    for name in files:
        digest.update(name.encode())
        try:
            digest.update(Path(name).read_bytes())
        except OSError:
            return
    stamp = digest.hexdigest()
    tag = hashlib.sha256("\n".join(files).encode()).hexdigest()[:12]
    stamp_file = Path(cached[-1]._cache.cache_path) / f"epc_kernels-{tag}.stamp"
    try:
        if stamp_file.read_text() == stamp:
            return
    except OSError:
        pass
    for d in cached:
        d._cache.flush()
    try:
        stamp_file.parent.mkdir(parents=True, exist_ok=True)
        stamp_file.write_text(stamp)
    except OSError:
        pass  # unwritable cache: numba then compiles in memory anyway
