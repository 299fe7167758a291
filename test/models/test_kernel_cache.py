"""The kernels' numba cache: one directory per version of the kernel sources."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from epc_ros.models import _jit


def test_fingerprint_follows_every_kernel_source(tmp_path):
    """Changing any kernel source (even one another kernel only calls) names a new cache."""
    for name in _jit.KERNEL_SOURCES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(_jit.PACKAGE / name, tmp_path / name)
    assert _jit.fingerprint(tmp_path) == _jit.FINGERPRINT
    for name in _jit.KERNEL_SOURCES:
        original = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(original + b"\n# edited\n")
        assert _jit.fingerprint(tmp_path) != _jit.FINGERPRINT, name
        (tmp_path / name).write_bytes(original)


def test_compiled_kernels_go_to_the_fingerprinted_directory(tmp_path):
    """With EPC_ROS_CACHE_DIR set, a kernel's compiled code lands in DIR/<fingerprint>/<folder>."""
    code = "from epc_ros.models.clutch import clutch_load; print(clutch_load(0.01, 1.0, 2.0, 3.0, 4.0))"
    env = {**os.environ, "EPC_ROS_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True)
    assert float(out.stdout) == pytest.approx(1.0 + 0.01 * (2.0 + 0.01 * (3.0 + 0.01 * 4.0)))
    index = list((tmp_path / _jit.FINGERPRINT / "models").glob("clutch.clutch_load-*.nbi"))
    assert index, sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))


def test_kernel_refuses_a_function_outside_the_kernel_sources():
    """A kernel in a file the fingerprint does not cover would go stale: refused."""
    def f(x):
        return x

    with pytest.raises(RuntimeError, match="KERNEL_SOURCES"):
        _jit.kernel(f)


def test_cache_dir_honours_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("EPC_ROS_CACHE_DIR", str(tmp_path / "a"))
    assert _jit.cache_dir() == tmp_path / "a" / _jit.FINGERPRINT
    monkeypatch.delenv("EPC_ROS_CACHE_DIR")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "b"))
    assert _jit.cache_dir() == tmp_path / "b" / "epc_ros" / _jit.FINGERPRINT
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "c"))
    assert _jit.cache_dir() == Path(tmp_path / "c" / "epc_ros" / "numba" / _jit.FINGERPRINT)
