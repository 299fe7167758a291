"""``kernel``: numba's ``njit(cache=True)`` for the model and solver kernels, with one cache
per version of the kernel sources, shared by every installation of that version.

numba's own cache lives beside each source file and is keyed on that file alone, not on the
functions it calls: after an edit of ``orifice.py`` a cached ``m1_rhs`` (in ``m1.py``)
would still run the old orifice code, and every new installation (a colcon workspace, a
pip install) compiles everything again (about 20 s) before its first step. So the kernels
get a cache locator of their own: the cache directory is named by a fingerprint of all
kernel sources (:data:`KERNEL_SOURCES`), under ``$EPC_ROS_CACHE_DIR``, else
``$NUMBA_CACHE_DIR/epc_ros``, else ``$XDG_CACHE_HOME/epc_ros/numba`` (default
``~/.cache/epc_ros/numba``). Any change to any
kernel source is a new directory (compiled afresh); the same sources anywhere (the editable
checkout, a colcon install of it) load the same compiled code. If that directory cannot be
written, numba's default locations are used.

Compiled with ``error_model="numpy"``: a division by zero gives inf/NaN (the step is then
rejected) instead of raising, and needs no check on every division.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba import njit
from numba.core import caching

PACKAGE = Path(__file__).resolve().parents[1]
KERNEL_SOURCES: tuple[str, ...] = (
    "models/_jit.py", "models/base.py", "models/orifice.py", "models/clutch.py", "models/m0.py", "models/m1.py",
    "simulation/rosenbrock.py", "simulation/problems.py", "control/_kernels.py", "ecu/_kernels.py",
    "io/float_text.py",
)
"""Files (relative to the package) that define kernels: their contents name the cache."""


def fingerprint(package: Path = PACKAGE) -> str:
    """Hash of the contents of all kernel sources below ``package``."""
    digest = hashlib.sha256()
    for name in KERNEL_SOURCES:
        digest.update(name.encode())
        digest.update((package / name).read_bytes())
    return digest.hexdigest()[:20]


FINGERPRINT = fingerprint()


def cache_dir() -> Path:
    """The directory holding the compiled kernels of this version of the sources."""
    if os.environ.get("EPC_ROS_CACHE_DIR"):
        root = Path(os.environ["EPC_ROS_CACHE_DIR"])
    elif os.environ.get("NUMBA_CACHE_DIR"):
        root = Path(os.environ["NUMBA_CACHE_DIR"]) / "epc_ros"
    else:
        root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "epc_ros" / "numba"
    return root / FINGERPRINT


class _KernelLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for the kernels: :func:`cache_dir` / the file's package folder."""

    def __init__(self, py_func, py_file: str, rel: Path) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_dir() / rel.parent)

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return FINGERPRINT  # the directory already names the sources' contents

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            rel = Path(py_file).resolve().relative_to(PACKAGE)
        except ValueError:
            return None  # not ours: numba's own locators decide
        if rel.as_posix() not in KERNEL_SOURCES:
            return None
        try:
            self = cls(py_func, py_file, rel)
            self.ensure_cache_path()
        except (OSError, RuntimeError):  # no home directory, or an unwritable cache
            return None
        return self


_LOCATORS = (vars(caching).get("CacheImpl") or vars(caching)["_CacheImpl"])._locator_classes
if _KernelLocator not in _LOCATORS:
    _LOCATORS.insert(0, _KernelLocator)


def kernel(fn=None, *, inline: bool = False):
    """Compile ``fn`` with ``njit(cache=True, error_model="numpy")``; ``fn`` must live in
    one of :data:`KERNEL_SOURCES` (so that its callers' caches follow its changes).
    ``@kernel(inline=True)``: a small helper inlined into its callers (numba IR inlining,
    for an inner loop's call overhead)."""
    if fn is None:
        return lambda f: kernel(f, inline=inline)
    path = Path(fn.__code__.co_filename).resolve()
    rel = path.relative_to(PACKAGE).as_posix() if path.is_relative_to(PACKAGE) else str(path)
    if rel not in KERNEL_SOURCES:
        raise RuntimeError(f"{rel}: a kernel source missing from epc_ros.models._jit.KERNEL_SOURCES")
    return njit(cache=True, error_model="numpy", inline="always" if inline else "never")(fn)


@kernel
def copy_into(dst, src) -> None:
    """dst[i] = src[i] for a 1-d or 2-d array. A loop rather than ``dst[:] = src``, whose
    shape check makes numba compile its error-message formatting (seconds per cold start)."""
    flat_dst, flat_src = dst.reshape(-1), src.reshape(-1)
    for i in range(flat_src.size):
        flat_dst[i] = flat_src[i]


@kernel
def fill(dst, value: float) -> None:
    """dst[...] = value for a 1-d or 2-d array (see :func:`copy_into`)."""
    flat = dst.reshape(-1)
    for i in range(flat.size):
        flat[i] = value
