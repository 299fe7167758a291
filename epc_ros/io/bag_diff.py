"""Comparing bags by their decoded contents (``epc-make-bags --check``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .bag_read import read_bag


def diff_bags(a: str | Path, b: str | Path, *, rtol: float = 1e-9, atol: float = 1e-12) -> list[str]:
    """Differences between two bags' decoded contents (empty if equivalent).

    Compares topics, message types, timestamps (exactly), values (within ``rtol``/``atol``,
    to allow for last-digit differences between numpy builds) and custom_data.
    """
    bag_a, bag_b = read_bag(a), read_bag(b)
    diffs: list[str] = []
    if set(bag_a.times) != set(bag_b.times):
        diffs.append(f"topics differ: {sorted(set(bag_a.times) ^ set(bag_b.times))}")
    for topic in sorted(set(bag_a.times) & set(bag_b.times)):
        ta, tb = bag_a.times[topic], bag_b.times[topic]
        if ta.shape != tb.shape or not np.array_equal(ta, tb):
            diffs.append(f"{topic}: timestamps differ ({ta.size} vs {tb.size} messages)")
            continue
        if topic in bag_a.events or topic in bag_b.events:
            if bag_a.events.get(topic) != bag_b.events.get(topic):
                diffs.append(f"{topic}: values differ")
            continue
        va, vb = bag_a.values[topic], bag_b.values[topic]
        if va.shape != vb.shape or not np.allclose(va, vb, rtol=rtol, atol=atol):
            diffs.append(f"{topic}: values differ")
        if bag_a.labels.get(topic) != bag_b.labels.get(topic):
            diffs.append(f"{topic}: layout labels differ")
    ca, cb = bag_a.custom_data, bag_b.custom_data
    for key in sorted(set(ca) | set(cb)):
        if ca.get(key) != cb.get(key):
            diffs.append(f"custom_data {key}: {ca.get(key)!r} vs {cb.get(key)!r}")
    return diffs
