"""The controller as the emulated ECU on the graph: a set-point stream that stops raises
U0101-87 on ``/epc/dtc`` within the timeout, its reaction goes out, the code passes when the
stream returns, and ``~/clear_dtc`` clears it."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import Trigger

from epc_ros import topics
from epc_ros.ecu import CODES, dtc_text
from epc_ros.nodes.dtc import QOS as DTC_QOS
from epc_ros.timing.realtime import may_use_fifo

TIMEOUT = 0.03
"""[s] the controller's setpoint_timeout here (its default)."""
DETECTION_MARGIN = 0.005
"""[s] detection after the timeout: the next plant sample (1 ms) and the set-point's own
delivery; the issue's target is 2 ms (printed)."""


class Codes:
    """``/epc/dtc`` as received: (receipt time [s, monotonic], {code: (level, values)})."""

    def __init__(self, graph) -> None:
        self._lock = threading.Lock()
        self.items: list[tuple[float, dict[str, tuple[int, dict[str, str]]]]] = []
        self.node = graph.probe(name="dtc_probe", record=[*topics.DUTY.values(), topics.X_PST])
        self.node.create_subscription(DiagnosticArray, topics.DTC, self._on, DTC_QOS)

    def _on(self, msg: DiagnosticArray) -> None:
        codes = {s.name: (s.level[0], {kv.key: kv.value for kv in s.values}) for s in msg.status}
        with self._lock:
            self.items.append((time.monotonic(), codes))

    def last(self) -> dict[str, tuple[int, dict[str, str]]]:
        with self._lock:
            return self.items[-1][1] if self.items else {}

    def level(self, code: str) -> int | None:
        got = self.last().get(code)
        return None if got is None else got[0]


SENDER = """
import select, sys, time
import rclpy
from std_msgs.msg import Float64
from epc_ros.nodes.qos import QOS
rclpy.init()
node = rclpy.create_node("setpoint_sender")
pub = node.create_publisher(Float64, "epc/x_ref", QOS)
while pub.get_subscription_count() < 1:
    time.sleep(0.05)
x, last, warm = float(sys.argv[1]), None, time.monotonic() + 1.0
while time.monotonic() < warm:  # the stream runs before the test watches it
    pub.publish(Float64(data=x))
    time.sleep(0.01)
print("matched", flush=True)
while not select.select([sys.stdin], [], [], 0)[0]:
    last = time.monotonic()  # before the publish: the controller's receipt is later
    pub.publish(Float64(data=x))
    time.sleep(0.01)
print(last, flush=True)
"""
"""A transmission controller's 100 Hz set-point stream, in its own process (SCHED_FIFO 40 where
permitted: a thread of the test process waits behind its GIL); stopped by a line on stdin, it
prints the monotonic time [s] of its last publish."""


class Sender:
    def __init__(self, graph, x_ref: float) -> None:
        prefix = ["chrt", "-f", "40"] if may_use_fifo(40) else []
        self.proc = subprocess.Popen([*prefix, sys.executable, "-c", SENDER, str(x_ref)], env=graph.env, text=True,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        graph.processes.append(self.proc)
        assert self.proc.stdout.readline().strip() == "matched"

    def stop(self) -> float:
        """Stop the stream; the time of its last set-point [s, monotonic]."""
        out, _ = self.proc.communicate("stop\n", timeout=30)
        return float(out.split()[-1])


def clear(graph, client) -> str:
    """Call ``~/clear_dtc``; its message (asserted successful)."""
    future = client.call_async(Trigger.Request())
    assert graph.wait_for(future.done, timeout=10)
    assert future.result().success
    return future.result().message


@pytest.mark.realtime
@pytest.mark.parametrize("reaction", ["exhaust", "hold"])
def test_set_point_timeout_is_detected_in_time_and_reacted_to(graph, reaction):
    codes = Codes(graph)
    graph.spawn("plant", {"model": "M1", "wait_for_subscribers": 2, "start_delay": 1.0})
    graph.spawn("controller", {"timeout_reaction": reaction, "setpoint_timeout": TIMEOUT})
    assert graph.wait_for(lambda: "U0101-87" in codes.last() and codes.node.count(topics.X_PST) > 0, timeout=60)
    assert codes.level("U0101-87") == 0, codes.items  # no set-point yet: nothing to time out
    stream = Sender(graph, 0.008)
    client = codes.node.create_client(Trigger, "/epc_controller/clear_dtc")
    assert client.wait_for_service(timeout_sec=10)
    clear(graph, client)  # DDS matched the new sender's writer first: its first set-points may have come in bursts
    n = len(codes.items)
    assert graph.wait_for(lambda: len(codes.items) > n, timeout=5)
    occurrences = codes.last()["U0101-87"][1]["occurrences"]
    time.sleep(1.5)
    assert codes.level("U0101-87") == 0, codes.last()  # a live 100 Hz stream: no false alarm
    assert codes.last()["U0101-87"][1]["occurrences"] == occurrences, codes.last()
    n_before = len(codes.node.array(topics.DUTY["se"]))
    last_sent = stream.stop()
    assert graph.wait_for(lambda: codes.level("U0101-87") == 2, timeout=5)
    values = codes.last()["U0101-87"][1]
    detection = float(values["first_failed"]) - last_sent  # both on CLOCK_MONOTONIC
    print(f"set-point timeout {reaction}: detected {detection * 1e3:.2f} ms after the last set-point "
          f"(timeout {TIMEOUT * 1e3:g} ms)")
    assert TIMEOUT < detection < TIMEOUT + DETECTION_MARGIN
    assert values["status"] == "0xAF" and int(values["occurrences"]) == int(occurrences) + 1  # failed, MIL
    time.sleep(0.3)
    se, be = (codes.node.array(topics.DUTY[v])[n_before:] for v in ("se", "be"))
    sl, bl = (codes.node.array(topics.DUTY[v]) for v in ("sl", "bl"))
    if reaction == "exhaust":
        assert se[-1] == 1.0 and be[-1] == 1.0 and sl[-1] == 0.0 and bl[-1] == 0.0
    else:  # hold: the law keeps the last set-point, no valve wide open for it
        assert not (se.size and se[-1] == 1.0 and be[-1] == 1.0)
    # the stream returns: the code passes (stored: WARN), the law tracks again
    stream = Sender(graph, 0.004)
    try:
        assert graph.wait_for(lambda: codes.level("U0101-87") == 1, timeout=5)
        assert codes.last()["U0101-87"][1]["status"] == "0x2E"  # failed this cycle, pending, confirmed, since clear
        time.sleep(1.5)
        x = codes.node.array(topics.X_PST)[-100:]
        assert np.all(np.abs(x - 0.004) < 0.5e-3), x  # the law tracks the new set-point again
    finally:
        stream.stop()
    # cleared through the service: U0101-87, and any other code a stalled machine confirmed
    assert clear(graph, client).startswith("cleared ")
    # the stream stopped again: after a clear the monitor tests anew and fails again
    assert graph.wait_for(lambda: codes.last().get("U0101-87", (0, {}))[1].get("occurrences") == "1"
                          and codes.level("U0101-87") == 2, timeout=5)


def test_clear_on_a_healthy_ecu_leaves_every_code_untested(graph):
    codes = Codes(graph)
    graph.spawn("plant", {"model": "M2", "wait_for_subscribers": 1, "start_delay": 0.5})
    graph.spawn("controller", {"setpoint_timeout": 0.0})
    every = sorted(dtc_text(c.number) for c in CODES)
    assert graph.wait_for(lambda: sorted(codes.last()) == every, timeout=60), sorted(codes.last())
    client = codes.node.create_client(Trigger, "/epc_controller/clear_dtc")
    assert client.wait_for_service(timeout_sec=10)
    before = codes.last()
    confirmed = {k: v for k, (_, v) in before.items() if int(v["status"], 16) & 0x08}
    assert clear(graph, client) == "cleared 0 confirmed trouble codes", (confirmed, before)
    n = len(codes.items)
    assert graph.wait_for(lambda: len(codes.items) > n, timeout=5)
    got = codes.last()
    assert sorted(got) == every and {"P0805-31", "P0806-29", "P1900-29", "U0101-87", "P0806-2A"} <= set(got)
    assert all(level == 0 and v["status"] in ("0x00", "0x50") for level, v in got.values())
    assert np.all([v["occurrences"] == "0" for _, v in got.values()])
