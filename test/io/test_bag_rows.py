"""BagWriter.write_rows writes the bag that one write() per message writes, byte for byte."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros import topics
from epc_ros.io.bag_meta import BagError
from epc_ros.io.bag_read import read_bag
from epc_ros.io.bag_writer import BagWriter


def test_write_rows_equals_one_write_per_message(tmp_path):
    rng = np.random.default_rng(3)
    n = 30_000  # about 2 MiB of messages: the batches cross chunk boundaries
    t_ns = 10**18 + np.arange(n, dtype=np.int64) * 1_000_000
    p_ch, x_pst = rng.uniform(1e5, 6e5, n), rng.uniform(0.0, 0.01, n)
    states = rng.standard_normal((n, 3))
    names = [topics.P_CH, topics.X_PST, topics.STATE]
    mcaps = []
    for how in ("write", "write_rows"):
        path = tmp_path / how / "bag"
        with BagWriter(path, {"model": "M1"}, compress=True) as w:
            w.write(topics.DUTY["sl"], int(t_ns[0]) - 1, 0.5)  # a message before
            w.add_topic(topics.STATE, label="p_ch,v_pst,x_pst")
            w.add_topic(topics.P_CH)
            w.add_topic(topics.X_PST)  # declarations pending for the next chunk
            if how == "write":
                for k in range(n):
                    for topic, v in zip(names, (p_ch[k], x_pst[k], states[k])):
                        w.write(topic, int(t_ns[k]), v)
            else:
                for a in range(0, n, 7_001):  # batches not aligned with the chunks
                    w.write_rows(names, t_ns[a:a + 7_001], [p_ch[a:a + 7_001], x_pst[a:a + 7_001],
                                                            states[a:a + 7_001]])
            assert w.count == 3 * n + 1
        mcaps.append((path / "bag.mcap").read_bytes())
        assert (path / "metadata.yaml").read_text() == (tmp_path / "write" / "bag" / "metadata.yaml").read_text()
    assert mcaps[0] == mcaps[1]
    bag = read_bag(tmp_path / "write_rows" / "bag")
    np.testing.assert_array_equal(bag.values[topics.P_CH], p_ch)
    np.testing.assert_array_equal(bag.values[topics.STATE], states)


def test_write_rows_needs_declared_topics(tmp_path):
    with BagWriter(tmp_path / "bag") as w:
        with pytest.raises(BagError, match="not declared"):
            w.write_rows([topics.P_CH], np.zeros(1, np.int64), [np.zeros(1)])
