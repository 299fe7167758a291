#!/usr/bin/env python3
"""Benchmark (not a pytest test): the evaluator recording every EPC topic at 1 kHz, the
recorders of base revisions against the working tree's, in the same run.

A publisher process sends all 8 EPC topics (p_ch, x_pst, state, then the 4 duty cycles and
x_ref) at ``--rate`` on absolute deadlines (a thread sleeping to each deadline; the node on
an EventsExecutor). Modes: ``wall``, no /clock, the evaluator stamps by receipt; ``sim``,
the k-th /clock before step k's messages, the evaluator with ``use_sim_time:=true``;
``clock``, the same /clock, the evaluator with ``stamp_outputs:=clock_count`` on the wall
clock. The evaluator runs as ``python -m epc_ros.nodes.evaluator --ros-args -p bag:=...``
in a subprocess; a base revision's from a ``git worktree`` on PYTHONPATH (removed after).

Measured: the evaluator's CPU [% of one core] from /proc/<pid>/stat (utime + stime) from the
first message sent until it has gone idle after the last one (catch-up included), divided
by the publishing time ("in window": only while publishing); messages recorded in the bag
against messages sent; inputs not stamped with their own step (the publisher sends them
right after that step's outputs); the bag checked as the tests check it: rosbags and
mcap_ros2 read it, values bit-identical to those sent, stamps as the evaluator documents
(/clock modes: step k's outputs at the k-th /clock; wall: step k's outputs share one
stamp, strictly increasing).

    python test/benchmarks/bench_recorder.py [--seconds 10] [--rate 1000] [--modes wall sim clock]
        [--base 7093e0a ...] [--runs 1]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASE = "7093e0a"
"""The recorder before issue 8 (deserialising subscriptions, re-serialising writer)."""
STATE_LABEL = "p_ch,x_pst,v_pst"
CLOCK0_NS = 1_767_225_600 * 10**9  # the bags' epoch (io.trace_bag.BAG_EPOCH_NS)
TICKS = os.sysconf("SC_CLK_TCK")


def value(j: int, k: int) -> float:
    """The j-th topic's k-th value: arbitrary doubles using all 52 mantissa bits."""
    return math.sin(0.37 * k + j) * 10.0 ** (j - 3) + k * 1e-9


def state(k: int) -> list[float]:
    return [value(10 + i, k) for i in range(3)]


def sent_topics() -> tuple[str, ...]:
    """The 8 EPC topics the publisher sends: those recorded but the stamped twins of the
    outputs (sensor_msgs types), in the recorder's order."""
    from epc_ros import topics
    from epc_ros.io.recorder import RECORDED

    return tuple(t for t in RECORDED if t not in topics.TWINS.values())


# ------------------------------------------------------------------ publisher process
def publisher(seconds: float, rate: float, clock: bool, out: str) -> None:
    """Publish every EPC topic at ``rate`` on absolute deadlines; counts to ``out``."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64, Float64MultiArray

    from epc_ros import topics
    from epc_ros.nodes.qos import QOS

    rclpy.init()
    node = Node("bench_publisher")
    pubs = {t: node.create_publisher(Float64MultiArray if t == topics.STATE else Float64, t, QOS)
            for t in sent_topics()}
    clock_pub = node.create_publisher(Clock, topics.CLOCK, QOS) if clock else None
    executor = EventsExecutor()
    executor.add_node(node)
    result: dict[str, object] = {}
    worker = threading.Thread(target=_publish, args=(pubs, clock_pub, seconds, rate, result), daemon=True)
    worker.start()
    while worker.is_alive():  # EventsExecutor.spin() busy-waits (100 % of a core): spin_once
        executor.spin_once(timeout_sec=0.05)
    give_up = time.monotonic() + 1.0  # keep the writers alive while the reliable samples drain
    while time.monotonic() < give_up:
        executor.spin_once(timeout_sec=0.05)
    if "sent" not in result:
        raise SystemExit("publisher: the evaluator never matched")
    result["cpu_s"] = time.process_time()
    Path(out).write_text(json.dumps(result))
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()


def _publish(pubs: dict, clock_pub, seconds: float, rate: float, result: dict[str, object]) -> None:
    """The publishing thread: every topic once per period, on absolute deadlines."""
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, MultiArrayLayout

    from epc_ros import topics

    sent_on = sent_topics()
    waited = [*pubs.values(), *([clock_pub] if clock_pub else [])]
    give_up = time.monotonic() + 30.0
    while any(p.get_subscription_count() < 1 for p in waited):
        if time.monotonic() > give_up:
            return
        time.sleep(0.05)
    time.sleep(2.0)  # the reader side matches after the writer side: let it catch up
    outputs = [topics.P_CH, topics.X_PST, topics.STATE]  # a plant's order, then the answers
    inputs = [t for t in sent_on if t not in outputs]
    index = {t: j for j, t in enumerate(sent_on)}
    msgs = {t: Float64() for t in sent_on if t != topics.STATE}
    arr = Float64MultiArray(layout=MultiArrayLayout(
        dim=[MultiArrayDimension(label=STATE_LABEL, size=3, stride=3)], data_offset=0))
    clock = Clock()
    sent: Counter = Counter()
    n = int(round(seconds * rate))
    late = 0
    print(json.dumps({"start": time.monotonic()}), flush=True)
    t0 = time.monotonic()
    for k in range(n):
        deadline = t0 + k / rate
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:
            late += 1
        if clock_pub is not None:
            t_ns = CLOCK0_NS + k * 1_000_000_000 // int(rate)
            clock.clock.sec, clock.clock.nanosec = divmod(t_ns, 10**9)
            clock_pub.publish(clock)
            sent[topics.CLOCK] += 1
        for t in outputs + inputs:
            if t == topics.STATE:
                arr.data = state(k)
                pubs[t].publish(arr)
            else:
                msgs[t].data = value(index[t], k)
                pubs[t].publish(msgs[t])
            sent[t] += 1
    end = time.monotonic()
    print(json.dumps({"end": end}), flush=True)
    result.update({"sent": dict(sent), "n": n, "late": late, "seconds": end - t0})


# ------------------------------------------------------------------ measurement
def cpu_s(pid: int) -> float:
    """utime + stime of process ``pid`` [s]."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def check_bag(bag: Path, n: int, clock: bool) -> tuple[list[str], int]:
    """What is wrong with the recorded bag (empty: counts, values and stamps exact), and how
    many inputs were not stamped with their own step (sent right after its outputs, so
    recorded after them unless the recorder saw them out of order)."""
    import numpy as np
    from mcap_ros2.reader import read_ros2_messages

    from epc_ros import topics
    from epc_ros.io.bag_read import read_bag

    problems: list[str] = []
    off = 0
    rec = read_bag(bag)
    mcap: Counter = Counter()
    for f in sorted(bag.glob("*.mcap")):
        for m in read_ros2_messages(str(f)):
            mcap[m.channel.topic] += 1
    steps = CLOCK0_NS + np.arange(n, dtype=np.int64) * 1_000_000
    for j, t in enumerate(sent_topics()):
        if rec.times.get(t, np.zeros(0)).size != n or mcap[t] != n:
            problems.append(f"{t}: {rec.times.get(t, np.zeros(0)).size} (rosbags), {mcap[t]} (mcap) of {n}")
            continue
        want = np.array([state(k) for k in range(n)]) if t == topics.STATE else np.array(
            [value(j, k) for k in range(n)])
        if not np.array_equal(rec.values[t].view(np.uint64), want.view(np.uint64)):
            problems.append(f"{t}: values not bit-identical")
        stamps = rec.times[t]
        if t in (topics.STATE, topics.P_CH, topics.X_PST):
            if clock and not np.array_equal(stamps, steps):
                problems.append(f"{t}: output stamps are not the k-th /clock")
            if not clock and np.any(np.diff(stamps) <= 0):
                problems.append(f"{t}: output stamps not strictly increasing")
        else:
            if clock and not np.all(np.isin(stamps, steps)):
                problems.append(f"{t}: input stamps not on a step's /clock")
            own = steps if clock else rec.times.get(topics.P_CH, np.zeros(0))
            off += int(np.count_nonzero(stamps != own)) if own.size == n else n
        if np.any(np.diff(stamps) < 0):
            problems.append(f"{t}: stamps run backwards")
    if not clock and all(rec.times.get(t, np.zeros(0)).size == n for t in (topics.STATE, topics.P_CH, topics.X_PST)):
        if not (np.array_equal(rec.times[topics.P_CH], rec.times[topics.X_PST])
                and np.array_equal(rec.times[topics.P_CH], rec.times[topics.STATE])):
            problems.append("outputs of one step do not share a stamp")
    if rec.labels.get(topics.STATE) != STATE_LABEL:
        problems.append(f"state label {rec.labels.get(topics.STATE)!r}")
    return problems, off


def run_case(name: str, pythonpath: Path, mode: str, seconds: float, rate: float, tmp: Path,
             env: dict[str, str]) -> dict[str, object]:
    clock = mode in ("sim", "clock")
    tag = f"{name}_{mode}_{time.monotonic_ns()}"
    bag, out = tmp / tag, tmp / f"{tag}_pub.json"
    args = ["-p", f"bag:={bag}", *{"sim": ["-p", "use_sim_time:=true"], "clock": ["-p", "stamp_outputs:=clock_count"],
                                   "wall": []}[mode]]
    ev = subprocess.Popen([sys.executable, "-m", "epc_ros.nodes.evaluator", "--ros-args", *args],
                          env={**env, "PYTHONPATH": str(pythonpath)}, cwd=tmp,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(1.0)
    pub = subprocess.Popen([sys.executable, __file__, "--publisher", out, "--seconds", str(seconds),
                            "--rate", str(rate), "--modes", mode], env={**env, "PYTHONPATH": str(ROOT)},
                           stdout=subprocess.PIPE, text=True)
    try:
        for line in pub.stdout:
            mark = json.loads(line)
            if "start" in mark:
                c0, w0 = cpu_s(ev.pid), time.monotonic()
            else:
                c1, w1 = cpu_s(ev.pid), time.monotonic()
                break
        give_up = time.monotonic() + 60.0
        while time.monotonic() < give_up:  # catch-up: until the evaluator idles (<= 2 % of a core)
            before, at = cpu_s(ev.pid), time.monotonic()
            time.sleep(0.5)
            if cpu_s(ev.pid) - before <= 0.01:
                break
        c2, w2 = before, at
        if pub.wait(timeout=30) != 0:
            raise RuntimeError(f"publisher failed ({pub.returncode})")
        ev.send_signal(signal.SIGINT)
        log, _ = ev.communicate(timeout=60)
        if ev.returncode != 0:
            raise RuntimeError(f"evaluator exit {ev.returncode}:\n{log}")
    finally:
        for proc in (pub, ev):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    res = json.loads(out.read_text())
    sent = sum(v for t, v in res["sent"].items() if t != "/clock")
    report = json.loads(Path(f"{bag}.json").read_text())
    problems, off = check_bag(bag, res["n"], clock)
    return {"name": name, "mode": mode, "cpu_window": 100 * (c1 - c0) / (w1 - w0),
            "cpu": 100 * (c2 - c0) / (w1 - w0), "catch_up_s": w2 - w1, "sent": sent,
            "recorded": sum(report["messages"].values()), "pub_cpu": 100 * res["cpu_s"] / res["seconds"],
            "late": res["late"], "off": off, "problems": problems}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--modes", nargs="+", default=["wall", "sim", "clock"], choices=["wall", "sim", "clock"])
    ap.add_argument("--base", nargs="+", default=[BASE], help="git revisions of 'before' recorders")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--publisher", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.publisher:
        publisher(args.seconds, args.rate, args.modes[0] != "wall", args.publisher)
        return
    from epc_ros.testing import free_domain_id  # within EPC_ROS_TEST_DOMAINS: never another run's domain

    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": os.environ.get("BENCH_DOMAIN_ID") or str(free_domain_id())}
    with tempfile.TemporaryDirectory(prefix="bench_recorder_") as tmpdir:
        tmp = Path(tmpdir)
        recorders: list[tuple[str, Path]] = []
        try:
            for rev in args.base:
                tree = tmp / f"tree_{rev}"
                subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(tree), rev],
                               check=True)
                recorders.append((rev, tree))
            recorders.append(("new", ROOT))
            print(f"evaluator recording 8 EPC topics at {args.rate:g} Hz ({args.seconds:g} s; sim, clock: + /clock), "
                  f"{', '.join(args.base)} vs the working tree, domain {env['ROS_DOMAIN_ID']}, load average "
                  f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
            print(f"{'recorder':<9} {'mode':<5} {'CPU [%]':>8} {'in window':>10} {'catch-up [s]':>13} "
                  f"{'sent':>7} {'recorded':>9} {'inputs off step':>16} {'pub CPU':>8} {'late':>6}  check", flush=True)
            for _ in range(args.runs):
                for mode in args.modes:
                    for name, path in recorders:
                        r = run_case(name, path, mode, args.seconds, args.rate, tmp, env)
                        print(f"{r['name']:<9} {r['mode']:<5} {r['cpu']:>8.1f} {r['cpu_window']:>10.1f} "
                              f"{r['catch_up_s']:>13.2f} {r['sent']:>7} {r['recorded']:>9} {r['off']:>16} "
                              f"{r['pub_cpu']:>8.1f} "
                              f"{r['late']:>6}  {'; '.join(r['problems']) or 'exact'}", flush=True)
        finally:
            for _, tree in recorders[:len(args.base)]:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=False)


if __name__ == "__main__":
    main()
