"""In-process delivery (epc_ros.nodes.intra) without a ROS graph: the outside-reader count."""

from __future__ import annotations

from epc_ros.nodes.intra import READERS_PERIOD, OutsideReaders


def test_outside_readers_are_counted_at_most_once_a_period_and_followed():
    """A publisher asks DDS for its readers once per period, not per message, and a reader that
    matches (or leaves) is seen within one period."""
    now, readers, asked = [0.0], [0], []

    def count() -> int:
        asked.append(now[0])
        return readers[0]

    outside = OutsideReaders(count, clock=lambda: now[0])
    assert not outside.any()
    readers[0] = 1
    now[0] = 0.5 * READERS_PERIOD
    assert not outside.any()  # counted at 0: not yet seen
    now[0] = READERS_PERIOD
    assert outside.any()
    for k in range(10):
        now[0] = READERS_PERIOD * (1.0 + k / 20)
        assert outside.any()
    assert asked == [0.0, READERS_PERIOD]
    readers[0] = 0
    now[0] = 2.0 * READERS_PERIOD
    assert not outside.any()
