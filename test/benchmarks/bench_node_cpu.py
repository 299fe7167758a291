#!/usr/bin/env python3
"""Benchmark (not a pytest test): CPU of the plant and the controller at 1 kHz (issue 20, "Cost").

Per model (default M1 and M0): plant (``epc_plant``, ``model:=M``, otherwise its defaults: wall
clock, 1 kHz) and controller (``epc_controller``, defaults) as processes, ``--readers`` reader
processes (default 3) each subscribing every plant and controller output (``/epc/p_ch``,
``/epc/x_pst``, ``/epc/state``, ``/epc/joint_states``, ``/epc/chamber_pressure``, the four
``/epc/duty/*``; raw, reliable depth 1000 as the recorder, or ``--reader-qos best_effort`` as
rviz), and a set-point driver process (``/epc/x_ref`` at 200 Hz, a 0-16 mm triangle, 2 s
period). Once the plant steps and every reader has a message on every topic, ``--warmup`` s later, each process's
CPU (utime + stime from /proc, [% of one core]) over ``--seconds``; per thread for plant and
controller (``/proc/PID/task``: ``main`` is the executor's thread, ``python`` other Python
threads such as the plant's stepping thread, the rest Fast DDS's by their names), and the
messages/s reader 0 received. In the same invocation before and after: the bare 1 kHz loop with
three publishes (``bench_realtime.bare_timer("thread")``) as the baseline. Printed against the
targets: plant M1 <= 25 %, M0 <= 35 %, controller <= 15 %.

``--variant LABEL=SPEC`` (repeatable) measures alternatives in the same run, alternating round by
round with the defaults (``--rounds``): SPEC is comma-separated ``ENV=VALUE`` (an environment
variable of both nodes, e.g. ``RMW_FASTRTPS_PUBLICATION_MODE=ASYNCHRONOUS``),
``plant.NAME=VALUE`` / ``controller.NAME=VALUE`` (a parameter), ``rev=REV`` (the ``epc_ros`` of
git revision REV), ``readers=N`` or ``reader_qos=reliable|best_effort``. The runs hold /tmp/epc_measure.lock (``flock``) at most ~150 s at a time.

    python test/benchmarks/bench_node_cpu.py [--models M1 M0] [--readers 3] [--seconds 8]
        [--reader-qos reliable|best_effort] [--variant LABEL=SPEC ...] [--rounds 1]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import select
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

from bench_controller import _extract as extract  # the same git archive of epc_ros
from bench_realtime import bare_timer, cpu_seconds, log_figures
from bench_realtime_load import MeasureLock

from epc_ros import topics

ROOT = Path(__file__).resolve().parents[2]
PLANT_OUT = (topics.P_CH, topics.X_PST, topics.STATE, topics.JOINT_STATES, topics.CHAMBER_PRESSURE)
OUTPUTS = (*PLANT_OUT, *topics.DUTY.values())
TARGETS = {"M1": 25.0, "M0": 35.0, "controller": 15.0}
"""Issue 20's budget [% of one core] at 1 kHz with three readers on each output."""
DRIVER_HZ = 200.0
MIN_RATE = 990.0
"""[msg/s] a run whose reader 0 saw fewer of a plant output was disturbed (not at 1 kHz): not tabled."""
CLK = os.sysconf("SC_CLK_TCK")


# ------------------------------------------------------------------ reader and driver (own processes)
def reader_main(index: int, qos_name: str) -> None:
    """Subscribe every output raw; "ready" on stdout once each has a message; on each stdin line
    the counts so far (JSON)."""
    import threading

    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import ReliabilityPolicy

    from epc_ros.nodes.messages import MESSAGES
    from epc_ros.nodes.qos import QOS
    from epc_ros.nodes.rclpy_compat import copy_qos

    qos = copy_qos(QOS)
    if qos_name == "best_effort":
        qos.reliability = ReliabilityPolicy.BEST_EFFORT
    rclpy.init()
    node = Node(f"bench_cpu_reader_{index}")
    counts = dict.fromkeys(OUTPUTS, 0)

    def count(topic: str) -> Any:
        def on(_raw: bytes) -> None:
            counts[topic] += 1
        return on

    for topic in OUTPUTS:
        node.create_subscription(MESSAGES[topics.TYPES[topic]], topic, count(topic), qos, raw=True)

    def answer() -> None:
        for _line in sys.stdin:
            print(json.dumps(counts), flush=True)

    executor = EventsExecutor()
    executor.add_node(node)
    while not all(counts.values()):
        executor.spin_once(timeout_sec=0.05)
    print("ready", flush=True)
    threading.Thread(target=answer, daemon=True).start()
    with contextlib.suppress(KeyboardInterrupt):
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.05)


def driver_main() -> None:
    """Publish /epc/x_ref at DRIVER_HZ: a 0-16 mm triangle of 2 s period."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64

    from epc_ros.nodes.qos import QOS

    rclpy.init()
    node = Node("bench_cpu_driver")
    pub = node.create_publisher(Float64, topics.X_REF, QOS)
    t0 = time.monotonic()
    msg = Float64()

    def send() -> None:
        phase = ((time.monotonic() - t0) / 2.0) % 1.0
        msg.data = 16e-3 * (1.0 - abs(2.0 * phase - 1.0))
        pub.publish(msg)

    node.create_timer(1.0 / DRIVER_HZ, send)
    executor = EventsExecutor()
    executor.add_node(node)
    with contextlib.suppress(KeyboardInterrupt):
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.05)


# ------------------------------------------------------------------ measuring
@dataclass(frozen=True)
class Variant:
    """What a run changes against the defaults: node environment, node parameters, epc_ros revision."""

    label: str
    env: dict[str, str] = field(default_factory=dict)
    params: dict[str, dict[str, str]] = field(default_factory=lambda: {"plant": {}, "controller": {}})
    rev: str = ""
    readers: int | None = None
    reader_qos: str = ""

    @classmethod
    def parse(cls, text: str) -> Variant:
        label, _, spec = text.partition("=")
        env: dict[str, str] = {}
        params: dict[str, dict[str, str]] = {"plant": {}, "controller": {}}
        rev, qos = "", ""
        readers: int | None = None
        for item in filter(None, spec.split(",")):
            key, sep, value = item.partition("=")
            node, dot, name = key.partition(".")
            if not sep or not label:
                raise SystemExit(f"bench_node_cpu: --variant {text!r}: LABEL=KEY=VALUE[,KEY=VALUE...]")
            if key == "rev":
                rev = value
            elif key == "readers" and value.isdigit():
                readers = int(value)
            elif key == "reader_qos" and value in ("reliable", "best_effort"):
                qos = value
            elif dot and node in params:
                params[node][name] = value
            elif key.isupper():
                env[key] = value
            else:
                raise SystemExit(f"bench_node_cpu: --variant {text!r}: {key!r} is not ENV, plant.NAME, "
                                 "controller.NAME, rev, readers (a count) or reader_qos (reliable|best_effort)")
        return cls(label, env, params, rev, readers, qos)


def threads(pid: int) -> dict[int, tuple[str, float]]:
    """Thread id -> (name, CPU [s]) of process ``pid`` (``main``: the thread of the process id)."""
    out = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        with contextlib.suppress(OSError):
            stat = (task / "stat").read_text()
            name = stat[stat.index("(") + 1:stat.rindex(")")]
            fields = stat.rsplit(")", 1)[1].split()
            tid = int(task.name)
            out[tid] = ("main" if tid == pid else name, (int(fields[11]) + int(fields[12])) / CLK)
    return out


def by_name(before: dict[int, tuple[str, float]], after: dict[int, tuple[str, float]], wall: float) -> dict[str, float]:
    """CPU [% of one core] over ``wall`` [s] per thread name (threads of one name summed; Fast DDS
    numbers its threads: the digits dropped)."""
    out: dict[str, float] = {}
    for tid, (name, cpu) in after.items():
        key = name.rstrip("0123456789.") or name
        out[key] = out.get(key, 0.0) + 100 * (cpu - before.get(tid, (name, 0.0))[1]) / wall
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def read_line(proc: subprocess.Popen, timeout: float) -> str:
    """The next stdout line of ``proc``; RuntimeError at its end or after ``timeout`` [s]."""
    assert proc.stdout is not None
    if not select.select([proc.stdout], [], [], timeout)[0]:
        raise RuntimeError(f"no answer within {timeout:g} s")
    line = proc.stdout.readline()
    if not line:
        raise RuntimeError("ended")
    return line.strip()


def wait_log(path: Path, text: str, proc: subprocess.Popen, timeout: float) -> None:
    """Wait until ``text`` is in the log file ``path`` of ``proc``; RuntimeError if it ends or ``timeout`` [s] passes."""
    end = time.monotonic() + timeout
    while text not in path.read_text():
        if proc.poll() is not None or time.monotonic() > end:
            raise RuntimeError(f"{path.name}: no {text!r} ({'exited' if proc.poll() is not None else 'timeout'})")
        time.sleep(0.05)


@contextlib.contextmanager
def processes() -> Iterator[list[subprocess.Popen]]:
    """A list to start processes into; each stopped (SIGINT, then SIGKILL) at the end."""
    procs: list[subprocess.Popen] = []
    try:
        yield procs
    finally:
        for p in procs:
            with contextlib.suppress(OSError):
                p.send_signal(2)
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def measure(model: str, variant: Variant, tree: Path, args: argparse.Namespace, logs: Path) -> dict[str, Any]:
    """One run: plant ``model`` and controller with ``variant``, the readers and the driver; CPU [%]
    per process and per thread, messages/s at reader 0, the nodes' shutdown figures (their logs
    in ``logs``: lateness [ms], update cost [us])."""
    from epc_ros.testing import free_domain_id, ros_args

    env = {**os.environ, "ROS_DOMAIN_ID": str(free_domain_id()), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "PYTHONUNBUFFERED": "1", "PYTHONPATH": str(ROOT)}
    node_env = {**env, **variant.env, "PYTHONPATH": str(tree)}
    me = [sys.executable, __file__]
    log = {name: open(logs / f"{name}.log", "w") for name in ("plant", "controller")}
    with processes() as procs, log["plant"], log["controller"]:
        def start(cmd: list[str], environ: dict[str, str], **kw: Any) -> subprocess.Popen:
            procs.append(subprocess.Popen(cmd, env=environ, text=True, **kw))
            return procs[-1]
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        plant = start([sys.executable, "-m", "epc_ros.nodes.plant",
                       *ros_args({"model": model, **variant.params["plant"]})], node_env,
                      stdout=log["plant"], stderr=subprocess.STDOUT)
        ctl = start([sys.executable, "-m", "epc_ros.nodes.controller", *ros_args(variant.params["controller"])],
                    node_env, stdout=log["controller"], stderr=subprocess.STDOUT)
        n_readers = args.readers if variant.readers is None else variant.readers
        readers = [start([*me, "--reader", str(i), "--reader-qos", variant.reader_qos or args.reader_qos], env,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
                   for i in range(n_readers)]
        start([*me, "--driver"], env, **quiet)
        wait_log(logs / "plant.log", "start condition met", plant, 90.0)  # stepping (also without readers)
        for r in readers:
            if (line := read_line(r, 90.0)) != "ready":
                raise RuntimeError(f"reader: {line!r}")
        time.sleep(args.warmup)

        def mark() -> dict[str, int]:
            if not readers:
                return {}
            assert readers[0].stdin is not None
            readers[0].stdin.write("\n")
            readers[0].stdin.flush()
            return json.loads(read_line(readers[0], 5.0))

        pids = {"plant": plant.pid, "controller": ctl.pid, **{f"reader {i}": r.pid for i, r in enumerate(readers)}}
        n0, w0 = mark(), time.monotonic()
        c0 = {name: cpu_seconds(pid) for name, pid in pids.items()}
        t0 = {name: threads(pids[name]) for name in ("plant", "controller")}
        time.sleep(args.seconds)
        wall = time.monotonic() - w0
        cpu = {name: 100 * (cpu_seconds(pid) - c0[name]) / wall for name, pid in pids.items()}
        per_thread = {name: by_name(t0[name], threads(pids[name]), wall) for name in t0}
        n1 = mark()
        for name, p in (("plant", plant), ("controller", ctl)):
            if p.poll() is not None:
                raise RuntimeError(f"{name} exited ({p.returncode})")
    rates = {t: (n1[t] - n0[t]) / wall for t in n1} if n1 else {}
    text = "".join((logs / f"{name}.log").read_text() for name in ("plant", "controller"))
    return {"model": model, "variant": variant.label, "cpu": cpu, "threads": per_thread, "rates": rates,
            "load_avg": os.getloadavg()[0], **log_figures(text)}


# ------------------------------------------------------------------ report
def print_run(r: dict[str, Any]) -> None:
    cpu, rates = r["cpu"], r["rates"]
    readers = [v for k, v in cpu.items() if k.startswith("reader")]
    print(f"{time.strftime('%H:%M:%S')} {r['model']} [{r['variant']}]: plant {cpu['plant']:5.1f} %, controller {cpu['controller']:5.1f} %, "
          f"readers {', '.join(f'{v:.1f}' for v in readers)} %; load average {r['load_avg']:.2f}", flush=True)
    for name in ("plant", "controller"):
        top = ", ".join(f"{k} {v:.1f}" for k, v in r["threads"][name].items() if v >= 0.5)
        print(f"    {name} threads [%]: {top}")
    print(f"    plant lateness p99 {r.get('late_p99', float('nan')):.2f} ms, {r.get('overruns', float('nan')):.0f} "
          f"overruns; controller update p50 {r.get('cost_p50', float('nan')):.0f} us, p99 "
          f"{r.get('cost_p99', float('nan')):.0f} us (over the whole run)")
    if rates:
        print("    reader 0 [msg/s]: " + ", ".join(f"{t.removeprefix('/epc/')} {v:.0f}" for t, v in rates.items()))
    if not valid(r):
        print(f"    DISTURBED: a plant output below {MIN_RATE:g} msg/s at reader 0; left out of the table")


def valid(r: dict[str, Any]) -> bool:
    """Whether reader 0 saw every plant output at 1 kHz (no readers: not checked)."""
    return all(r["rates"].get(t, MIN_RATE) >= MIN_RATE for t in PLANT_OUT)


def median(values: list[float]) -> float:
    v = sorted(values)
    return 0.5 * (v[(len(v) - 1) // 2] + v[len(v) // 2])


def print_table(runs: list[dict[str, Any]], baseline: list[float], readers: int) -> None:
    """Median CPU per model and variant against the targets."""
    base = ", ".join(f"{b:.1f} %" for b in baseline)
    print(f"\nCPU [% of one core], median of the rounds; {readers} readers on each output; bare 1 kHz loop with three "
          f"publishes: {base}")
    print("| model | variant | plant | target | controller | target | load average |")
    print("|---|---|---|---|---|---|---|")
    runs = [r for r in runs if valid(r)]
    for key in dict.fromkeys((r["model"], r["variant"]) for r in runs):
        rs = [r for r in runs if (r["model"], r["variant"]) == key]
        plant, ctl = median([r["cpu"]["plant"] for r in rs]), median([r["cpu"]["controller"] for r in rs])
        t_p, t_c = TARGETS[key[0]] if key[0] in TARGETS else float("nan"), TARGETS["controller"]
        loads = [r["load_avg"] for r in rs]
        print(f"| {key[0]} | {key[1]} | {plant:.1f} | <= {t_p:g} {'PASS' if plant <= t_p else 'MISS'} | {ctl:.1f} | "
              f"<= {t_c:g} {'PASS' if ctl <= t_c else 'MISS'} | {min(loads):.1f}-{max(loads):.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    ap.add_argument("--models", nargs="+", default=["M1", "M0"])
    ap.add_argument("--readers", type=int, default=3, help="reader processes, each on every output")
    ap.add_argument("--reader-qos", choices=("reliable", "best_effort"), default="reliable")
    ap.add_argument("--seconds", type=float, default=8.0, help="measured span [s]")
    ap.add_argument("--warmup", type=float, default=1.0, help="[s] after every reader has every output")
    ap.add_argument("--variant", action="append", default=[], metavar="LABEL=SPEC")
    ap.add_argument("--rounds", type=int, default=1, help="rounds of all variants (alternating)")
    ap.add_argument("--reader", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--driver", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.reader is not None:
        reader_main(args.reader, args.reader_qos)
        return
    if args.driver:
        driver_main()
        return
    if args.readers < 0 or args.seconds <= 0 or args.rounds < 1:
        raise SystemExit("bench_node_cpu: --readers >= 0, --seconds > 0, --rounds >= 1")
    variants = [Variant("defaults"), *(Variant.parse(v) for v in args.variant)]
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    lock = MeasureLock()
    runs: list[dict[str, Any]] = []
    with TemporaryDirectory() as tmp:
        trees = {v.label: extract(v.rev, Path(tmp) / v.label) if v.rev else ROOT for v in variants}
        lock.take()
        baseline = [bare_timer("thread")["cpu"]]
        for _ in range(args.rounds):
            for model in args.models:
                for v in variants:
                    lock.take()
                    r = measure(model, v, trees[v.label], args, Path(tmp))
                    runs.append(r)
                    print_run(r)
                    lock.turn()
        lock.take()
        baseline.append(bare_timer("thread")["cpu"])
        lock.release()
    print_table(runs, baseline, args.readers)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
