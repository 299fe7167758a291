"""io.formats: the one bag-or-CSV decision and the checked trace loader; io.atomic writes."""

from __future__ import annotations

import dataclasses
import os
import stat
import threading

import numpy as np
import pytest

from epc_ros.io.atomic import atomic_bytes, atomic_text
from epc_ros.io.bag_meta import BagError
from epc_ros.io.formats import check_trace, load_trace, resolve
from epc_ros.io.table import TableError
from epc_ros.io.trace_bag import write_trace_bag
from epc_ros.io.trace_csv import save_trace_csv
from epc_ros.trace import Trace


def _trace(n: int = 5) -> Trace:
    t = np.linspace(0.0, 0.04, n)
    return Trace(t=t, p_ch=1e5 + 1e6 * t, x_pst=0.1 * t, duty=np.zeros((n, 4)), states=np.zeros((n, 0)),
                 state_names=(), model="M1")


def test_resolve_decides_bag_or_csv(tmp_path):
    """A bag directory and its .mcap file are the bag; any other existing path is CSV."""
    bag = write_trace_bag(tmp_path / "bag", _trace())
    mcap = next(bag.glob("*.mcap"))
    csv = tmp_path / "t.csv"
    csv.write_text("t,p_ch,x_pst\n")
    assert resolve(bag) == ("bag", bag)
    assert resolve(mcap) == ("bag", bag)
    assert resolve(csv) == ("csv", csv)


def test_resolve_refuses_missing_paths_and_plain_directories(tmp_path):
    """No such path: TableError; a directory without metadata.yaml: BagError."""
    with pytest.raises(TableError, match="no such file or directory"):
        resolve(tmp_path / "none")
    with pytest.raises(BagError, match="not a rosbag2 bag"):
        resolve(tmp_path)


def test_load_trace_round_trips_csv_and_bag(tmp_path):
    """A trace written as CSV and as a bag loads back with the same samples."""
    tr = _trace()
    save_trace_csv(tr, tmp_path / "t.csv")
    bag = write_trace_bag(tmp_path / "bag", tr)
    for path in (tmp_path / "t.csv", bag):
        back = load_trace(path)
        np.testing.assert_allclose(back.t, tr.t, atol=1e-9)
        np.testing.assert_allclose(back.p_ch, tr.p_ch, rtol=1e-9)
        np.testing.assert_allclose(back.x_pst, tr.x_pst, rtol=1e-9)


def test_load_trace_bag_only_refuses_a_csv(tmp_path):
    """bag_only=True (tools that need recorded conditions) refuses a trace CSV."""
    save_trace_csv(_trace(), tmp_path / "t.csv")
    with pytest.raises(BagError, match="not a rosbag2 bag directory"):
        load_trace(tmp_path / "t.csv", bag_only=True)


@pytest.mark.parametrize("change, needle", [
    ({"p_ch": np.array([1e5, np.nan, 1e5, 1e5, 1e5])}, "p_ch is nan at sample 2"),
    ({"x_pst": np.array([0.0, 0.0, 0.0, np.inf, 0.0])}, "x_pst is inf at sample 4"),
    ({"t": np.array([0.0, 0.01, 0.01, 0.03, 0.04])}, "t must increase strictly (sample 3: t=0.01)"),
])
def test_check_trace_refuses_non_finite_and_unordered(change, needle):
    """NaN/inf in a signal or a repeated time: TableError naming signal and sample."""
    with pytest.raises(TableError) as exc:
        check_trace(dataclasses.replace(_trace(), **change), "src")
    assert str(exc.value).startswith("src: ") and needle in str(exc.value)


def test_check_trace_needs_two_samples():
    """One sample is no trace."""
    with pytest.raises(TableError, match="1 sample"):
        check_trace(_trace(1), "src")


def test_nan_in_a_bag_is_refused_on_load(tmp_path):
    """A NaN recorded in a bag is refused by load_trace, not turned into chi = nan."""
    tr = _trace()
    bag = write_trace_bag(tmp_path / "bag", dataclasses.replace(tr, p_ch=np.where(tr.t > 0.02, np.nan, tr.p_ch)))
    with pytest.raises(TableError, match="p_ch is nan at sample 4"):
        load_trace(bag)


def test_atomic_write_is_complete_or_absent(tmp_path):
    """An error inside leaves neither the target nor a temporary; success renames onto the
    target (replacing an old one) with the usual umask permissions."""
    out = tmp_path / "o.txt"
    out.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_text(out) as fh:
            fh.write("half")
            raise RuntimeError("disk gone")
    assert out.read_text() == "old" and list(tmp_path.iterdir()) == [out]
    with atomic_bytes(out) as fh:
        fh.write(b"\x89PNG")
    assert out.read_bytes() == b"\x89PNG" and list(tmp_path.iterdir()) == [out]
    umask = os.umask(0o022)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_atomic_write_to_a_fifo_writes_in_place(tmp_path):
    """A target that is no regular file (a FIFO here; /dev/null, /dev/stdout alike) is
    written in place: it stays what it is, and its reader gets the data."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    with atomic_text(fifo) as fh:
        fh.write("t,p_ch\n")
    reader.join(timeout=60)
    assert got == [b"t,p_ch\n"] and stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]
