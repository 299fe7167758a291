#!/usr/bin/env python3
"""Benchmark (not a pytest test): real time that holds on a busy machine (issue 20).

Cells {nothing, one busy loop, two busy loops} x {M1, M0} x {priority on, off}, ``--runs`` runs
each; run i of every cell replays the same seeded random clutch profile (ramps 2-100 mm/s,
steps and holds within 0-16 mm, about 6 s). The runs hold /tmp/epc_measure.lock (``flock``)
in groups of at most 150 s, so that others measuring on this machine take turns. One run:

- the busy loops (``python3 -c 'while True: pass'``, normal priority) start first;
- evaluator (a bag per run), controller and plant (1 kHz wall clock, ``clock_mode:=node``) as
  processes with their defaults; priority off: ``thread_priority:=0`` for plant and controller;
- an outside set-point client in its own process (``--client``) publishes ``/epc/x_ref`` at
  200 Hz on absolute deadlines and records what it sent and the stamped samples and duty
  cycles it receives, each with its time (system clock, the nodes' clock) in its callback;
  SCHED_FIFO 60 with priority on, the normal scheduler with it off;
- CPU [% of one core] of plant and controller from /proc over the profile; the plant's and the
  controller's shutdown logs (lateness, update cost, superseded samples).

Scored afterwards (at nice 19): RMS |x_pst - x_sent| of the bag's ``/epc/joint_states`` at
their stamps against the set-point as the client sent it (a zero-order hold of its log), over
the profile, divided by the same RMS of the offline closed loop (``run_closed_loop``, the
default controller) on that sent set-point with the loop delay measured in the run. The loop
delay of a duty message the client received: from the stamp of the newest joint state the
client had received before it to the plant grid point at which it takes effect, the client's
own lag taken out (:func:`loop_delays`); the run's delay is the median (a whole number of
periods). The client takes its messages raw (CDR bytes) and prints its lag (reception minus
stamp): a client that falls behind would see fewer samples/s than the plant sends. Beside each
ratio, the profile's own spread: the worst of three offline loops whose duty cycles act up to
0.5 ms late (seeded), against the same offline loop; where a hold's entry pressure or a
stick-slip release decides the RMS, a profile's spread reaches 1.1 and more.

    python test/benchmarks/bench_realtime_load.py [--runs 10] [--models M1 M0] [--loads 0 1 2]
        [--priority on off] [--cells LOAD:MODEL:on|off ...] [--seed 0] [--out DIR] [--holds]
    python test/benchmarks/bench_realtime_load.py --analyse DIR   # score and print DIR's runs again

``--holds``: also the held set-point sequence (60 targets uniform in 0-16 mm, each held 0.5-2
s; M0, priority on, nothing beside it), wall clock against the offline loop with the measured
delay: holds whose mean x_pst over their last 30 % ends beyond 0.3 mm, mean and worst end error
(``--runs 0 --holds``: only that). DIR (default ``out/bench_realtime_load``) keeps each run's
bag, node logs and client record, and ``runs.json`` with every run's figures. Also printed: a
bare 1 kHz loop (bench_realtime.py's) as the CPU baseline, measured in the same invocation.
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import json
import math
import os
import select
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from bench_realtime import bare_timer, cpu_seconds, log_figures

from epc_ros import topics
from epc_ros.control.profiles import STEP, XRefProfile, from_knots, random_profile

ROOT = Path(__file__).resolve().parents[2]
LOCK = Path("/tmp/epc_measure.lock")
DOMAINS = (200, 230)
DT_NS = 1_000_000
"""The plant's step [ns] (1 kHz)."""
SEND_HZ = 200.0
CLIENT_FIFO = 60
BUSY = ["python3", "-c", "while True: pass"]
LOADS = {0: "nothing", 1: "one busy loop", 2: "two busy loops"}
NODES = ("plant", "controller", "evaluator")
WORSE = 1.3
"""Runs worse than this many times their offline loop are listed with bag and seed."""
HOLD_BAND = 0.3e-3  # [m]
SILENT = 150.0
"""A controller that sent no duty message for this long [ms] (it republishes every 100 ms) was silent."""


@dataclass(frozen=True)
class Cell:
    """One cell: ``load`` busy loops beside the run, plant ``model``, real-time ``priority`` on or off."""

    load: int
    model: str
    priority: bool

    @property
    def key(self) -> str:
        return f"{self.load}:{self.model}:{'on' if self.priority else 'off'}"

    @property
    def label(self) -> str:
        return f"{LOADS[self.load]:14s} {self.model} priority {'on ' if self.priority else 'off'}"

    @classmethod
    def parse(cls, key: str) -> Cell:
        load, model, prio = key.split(":")
        return cls(int(load), model, prio == "on")


# ------------------------------------------------------------------ profiles
def hold_sequence(seed: int, n: int = 60) -> tuple[XRefProfile, np.ndarray]:
    """``n`` set-points uniform in 0-16 mm, each stepped to and held 0.5-2 s: the profile [m]
    and the holds' rows (start [s], end [s], target [m])."""
    rng = np.random.default_rng(seed)
    t = 0.2
    knots, holds = [(0.0, 0.0), (t, 0.0)], []
    for _ in range(n):
        x, span = rng.uniform(0.0, 16e-3), rng.uniform(0.5, 2.0)
        knots += [(t + STEP, x), (t + span, x)]
        holds.append((t, t + span, x))
        t += span
    return from_knots(knots, name=f"holds_{seed}"), np.array(holds)


@dataclass(frozen=True)
class Sent:
    """The set-point as the client sent it: a zero-order hold of (``t`` [s since the plant's step
    0], ``x`` [m]); 0 before the first send (the piston rests at 0 and the controller holds it)."""

    t: np.ndarray
    x: np.ndarray

    def __call__(self, t: Any) -> Any:
        i = np.searchsorted(self.t, t, side="right") - 1
        out = np.where(i >= 0, self.x[np.maximum(i, 0)], 0.0)
        return float(out) if np.ndim(out) == 0 else out


# ------------------------------------------------------------------ the outside client (own process)
def client_main(config: Path) -> None:
    """The set-point client: wait for the loop, publish the profile at ``rate_hz`` on absolute
    deadlines ("start"/"end" on stdout), then save sends and receptions to ``out`` (npz)."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import FluidPressure, JointState
    from std_msgs.msg import Float64

    from epc_ros.io.cdr import stamp_ns
    from epc_ros.models.parameters import VALVES
    from epc_ros.nodes.qos import QOS
    from epc_ros.timing.deadlines import DeadlineGrid, DeadlineLoop
    from epc_ros.timing.realtime import make_realtime

    cfg = json.loads(config.read_text())
    profile = from_knots(cfg["knots"])
    rclpy.init()
    node = Node("bench_setpoint_client")
    pub = node.create_publisher(Float64, topics.X_REF, QOS)
    joint: list[tuple[int, int]] = []  # (stamp, reception) [ns]
    pressure: list[int] = []
    duty: list[int] = []

    def on_joint(raw: bytes) -> None:
        joint.append((stamp_ns(raw), time.time_ns()))

    # best effort, as rviz or Foxglove read a sensor: a reliable reader would hold every sample
    # behind a lost one until the writer's next heartbeat (3 s) and report a stall of its own.
    # Raw (the CDR bytes, the stamp read from them): about 3600 messages/s arrive, and a client
    # that deserialises each in Python fell behind until its shared-memory port (512 messages)
    # was full, receiving everything 142 ms late
    seen = QoSProfile(depth=QOS.depth, history=QOS.history, reliability=ReliabilityPolicy.BEST_EFFORT)
    node.create_subscription(JointState, topics.JOINT_STATES, on_joint, seen, raw=True)
    node.create_subscription(FluidPressure, topics.CHAMBER_PRESSURE, lambda m: pressure.append(time.time_ns()), seen,
                             raw=True)
    for v in VALVES:
        node.create_subscription(Float64, topics.DUTY[v], lambda m: duty.append(time.time_ns()), seen, raw=True)
    executor = EventsExecutor()
    executor.add_node(node)
    status = make_realtime(int(cfg["priority"]))

    def spin_until(done: Any, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while not done() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        return bool(done())

    if not spin_until(lambda: pub.get_subscription_count() >= 2 and joint, 120.0):
        print("no loop", flush=True)
        sys.exit(1)
    spin_until(lambda: False, 0.3)
    sends: list[tuple[int, float]] = []
    msg = Float64()

    def send(k: int, t_k: float, late: float) -> bool:
        if t_k > profile.t_end:
            return False
        msg.data = float(profile(t_k))
        sends.append((time.time_ns(), msg.data))
        pub.publish(msg)
        return True

    loop = DeadlineLoop(DeadlineGrid(1.0 / cfg["rate_hz"], time.monotonic(), max_catch_up=1), send,
                        now=time.monotonic, sleep=time.sleep)
    print("start", flush=True)
    loop.start("bench_sends")
    spin_until(lambda: not loop.running, profile.t_end + 60.0)
    print("end", flush=True)
    spin_until(lambda: False, 0.2)
    late = loop.log.figures()
    np.savez_compressed(cfg["out"], send_ns=np.array([s[0] for s in sends], np.int64),
                        send_x=np.array([s[1] for s in sends], float),
                        joint=np.array(joint, np.int64), pressure_rx=np.array(pressure, np.int64),
                        duty_rx=np.array(duty, np.int64), send_late_p99=late.late_p99, send_late_max=late.late_max,
                        realtime=status.summary())


# ------------------------------------------------------------------ measuring
class MeasureLock:
    """/tmp/epc_measure.lock (``flock``), held over groups of runs of at most ``max_hold`` [s]:
    who else measures on this machine waits for a group, and we for them."""

    def __init__(self, max_hold: float = 150.0) -> None:
        self.max_hold = max_hold
        self._fh: Any = None
        self._since = 0.0

    def take(self) -> None:
        """Hold the lock (waiting for it unless held already)."""
        if self._fh is None:
            self._fh = open(LOCK, "a")
            fcntl.flock(self._fh, fcntl.LOCK_EX)
            self._since = time.monotonic()

    def turn(self) -> None:
        """After a run: let others have a turn once held ``max_hold``."""
        if time.monotonic() - self._since > self.max_hold:
            self.release()

    def release(self) -> None:
        if self._fh is not None:
            fcntl.flock(self._fh, fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None


@contextlib.contextmanager
def busy_loops(n: int) -> Iterator[None]:
    """``n`` busy loops at normal priority for the duration; killed after."""
    procs = [subprocess.Popen(BUSY) for _ in range(n)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def wait_line(proc: subprocess.Popen, word: str, timeout: float) -> None:
    """Read ``proc``'s stdout up to a line ``word``; RuntimeError at its end or after ``timeout`` [s]."""
    assert proc.stdout is not None
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if select.select([proc.stdout], [], [], 0.5)[0]:
            line = proc.stdout.readline()
            if not line:
                raise RuntimeError(f"client ended before {word!r}")
            if line.strip() == word:
                return
    raise RuntimeError(f"client: no {word!r} within {timeout:g} s")


def measure_run(cell: Cell, profile: XRefProfile, run_dir: Path) -> dict[str, Any]:
    """One run of ``cell`` on ``profile`` (the caller holds the lock); its raw record (paths, CPU [%],
    log figures)."""
    from epc_ros.testing import EpcGraph, free_domain_id
    from epc_ros.timing.realtime import policy_of

    run_dir.mkdir(parents=True, exist_ok=True)
    config = run_dir / "client.json"
    config.write_text(json.dumps({"knots": np.column_stack([profile.t, profile.x_ref]).tolist(), "rate_hz": SEND_HZ,
                                  "priority": CLIENT_FIFO if cell.priority else 0, "out": str(run_dir / "client.npz")}))
    rt = {} if cell.priority else {"thread_priority": 0}
    params = {"evaluator": {"bag": str(run_dir / "bag"), "overwrite": True}, "controller": rt,
              "plant": {"model": cell.model, "clock_mode": "node", "wait_for_subscribers": 3, "start_delay": 1.5, **rt}}
    with contextlib.ExitStack() as stack:
        stack.enter_context(busy_loops(cell.load))
        g = stack.enter_context(EpcGraph(free_domain_id(*DOMAINS)))
        logs = {n: stack.enter_context(open(run_dir / f"{n}.log", "w")) for n in (*NODES, "client")}
        procs = {n: g.spawn(n, params[n], stdout=logs[n]) for n in NODES}
        client = subprocess.Popen([sys.executable, __file__, "--client", str(config)], env=g.env, text=True,
                                  stdout=subprocess.PIPE, stderr=logs["client"])
        g.processes.append(client)
        procs["client"] = client
        wait_line(client, "start", 150.0)
        c0, w0 = {n: cpu_seconds(p.pid) for n, p in procs.items()}, time.monotonic()
        policy = {n: "{} {}".format(*policy_of(procs[n].pid)) for n in ("plant", "controller", "client")}
        wait_line(client, "end", profile.t_end + 60.0)
        wall = time.monotonic() - w0
        cpu = {n: 100 * (cpu_seconds(p.pid) - c0[n]) / wall for n, p in procs.items()}
        client.wait(30)
        time.sleep(0.3)
        for n in NODES:
            g.stop(procs[n])
    text = "".join((run_dir / f"{n}.log").read_text() for n in ("plant", "controller"))
    return {"cell": cell.key, "dir": str(run_dir), "cpu": cpu, "policy": policy, "load_avg": os.getloadavg()[0],
            **log_figures(text)}


# ------------------------------------------------------------------ scoring
def window_rms(t: np.ndarray, x: np.ndarray, sent: Sent, window: tuple[float, float]) -> float:
    """RMS [m] of ``x`` at ``t`` [s] against the sent set-point, over ``window`` [s]."""
    m = (t >= window[0]) & (t <= window[1])
    return float(np.sqrt(np.mean((x[m] - sent(t[m])) ** 2)))


def loop_delays(joint: np.ndarray, duty_rx: np.ndarray, window_ns: tuple[int, int]) -> np.ndarray:
    """Loop delay [s] of each duty message received in ``window_ns``: from the stamp of the newest
    joint state (``joint``: rows stamp, reception [ns]) received before it to the grid point the
    duty takes effect at (the first step time at or after its arrival at the plant). The arrival
    is taken as the stamp plus the plant's own latency (the least reception minus stamp of a
    joint state at the client) plus the time between the two receptions at the client. Any further lag of the client's cancels (both messages wait in the same queue), so
    a client that falls behind does not make the loop look slower."""
    d = np.sort(duty_rx[(duty_rx >= window_ns[0]) & (duty_rx <= window_ns[1])])
    rx, stamps = joint[:, 1], joint[:, 0]
    order = np.argsort(rx, kind="stable")
    rx, stamps = rx[order], stamps[order]
    i = np.searchsorted(rx, d, side="right") - 1
    d, i = d[i >= 0], i[i >= 0]
    latency = np.min(rx - stamps)
    after = np.maximum(d - rx[i] + latency, 1)  # arrival after the newest stamp [ns]
    return -(-after // DT_NS) * DT_NS * 1e-9


@dataclass(frozen=True)
class RunData:
    """One run read back: the plant's step-0 stamp [ns], the bag's stamped x_pst (``t`` [s since
    step 0], ``x`` [m]), the sent set-point, the profile window [s] and the client's record."""

    epoch_ns: int
    t: np.ndarray
    x: np.ndarray
    sent: Sent
    window: tuple[float, float]
    client: dict[str, np.ndarray]


def load_run(run_dir: Path) -> RunData:
    """The bag and the client record of a measured run."""
    from epc_ros.io.bag_read import read_bag

    client = dict(np.load(run_dir / "client.npz"))
    bag = read_bag(run_dir / "bag", only=(topics.JOINT_STATES,))
    stamps = bag.stamps[topics.JOINT_STATES]
    epoch = int(stamps[0])
    send_t = (client["send_ns"] - epoch) * 1e-9
    return RunData(epoch, (stamps - epoch) * 1e-9, bag.values[topics.JOINT_STATES], Sent(send_t, client["send_x"]),
                   (float(send_t[0]), float(send_t[-1])), client)


JITTER = 0.5e-3
"""Application jitter [s] of the offline loops that show the profile's own spread (:func:`score_run`)."""
JITTER_SEEDS = (1, 2, 3)


def offline(model: str, sent: Sent, t_end: float, delay: float, jitter: float = 0.0,
            seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], x_pst [m]) of the offline closed loop on the sent set-point with loop ``delay`` [s]
    (and ``jitter`` [s] of seeded application times)."""
    from epc_ros.control import ControllerParams, PositionController, run_closed_loop
    from epc_ros.models import make_model

    res = run_closed_loop(make_model(model), PositionController(ControllerParams()), sent, t_end, delay=delay,
                          jitter=jitter, seed=seed)
    return res.t, res.x_pst


def score_run(raw: dict[str, Any]) -> dict[str, Any]:
    """RMS against the sent set-point, real time and offline with the measured delay, samples/s seen
    outside, loop delays [ms]."""
    run = load_run(Path(raw["dir"]))
    c = run.client
    window_ns = (int(c["send_ns"][0]), int(c["send_ns"][-1]))
    span = (window_ns[1] - window_ns[0]) * 1e-9
    delays = loop_delays(c["joint"], c["duty_rx"], window_ns)
    delay = float(np.median(delays))
    t_off, x_off = offline(Cell.parse(raw["cell"]).model, run.sent, run.window[1], delay)
    rms_rt, rms_off = window_rms(run.t, run.x, run.sent, run.window), window_rms(t_off, x_off, run.sent, run.window)
    # the profile's own spread: the same offline loop with its duty cycles applied up to JITTER late
    # (a hold's entry and a stick-slip release shift with it; on some profiles by 10 % in RMS)
    spread = max(window_rms(*offline(Cell.parse(raw["cell"]).model, run.sent, run.window[1], delay, JITTER, s),
                            run.sent, run.window) for s in JITTER_SEEDS) / rms_off
    rx = c["joint"][:, 1]
    lag = (rx - c["joint"][:, 0]) * 1e-6
    return {**silences(c, window_ns), "rms_rt": rms_rt, "rms_off": rms_off, "ratio": rms_rt / rms_off, "spread": spread,
            "client_lag_p50_ms": float(np.median(lag)), "client_lag_p99_ms": float(np.percentile(lag, 99)),
            "delay_ms": 1e3 * delay,
            "delay_p99_ms": 1e3 * float(np.percentile(delays, 99)), "delay_max_ms": 1e3 * float(delays.max()),
            "samples_per_s": np.count_nonzero((rx >= window_ns[0]) & (rx <= window_ns[1])) / span,
            "recorded": int(run.t.size), "send_late_p99_ms": 1e3 * float(c["send_late_p99"])}


def silences(client: dict[str, np.ndarray], window_ns: tuple[int, int]) -> dict[str, float]:
    """Longest gaps [ms] in the profile window between duty messages and between joint states the
    client received: the controller republishes all four duty cycles every 0.1 s, so a duty gap
    beyond SILENT means it published nothing (stalled or starved) while the plant went on."""
    def gap(t: np.ndarray) -> float:
        t = np.sort(t[(t >= window_ns[0]) & (t <= window_ns[1])])
        return 1e-6 * float(np.diff(t).max()) if t.size > 1 else math.nan
    return {"duty_gap_ms": gap(client["duty_rx"]), "joint_gap_ms": gap(client["joint"][:, 1])}


def hold_errors(t: np.ndarray, x: np.ndarray, holds: np.ndarray, offset: float) -> np.ndarray:
    """End error [m] of each hold (rows start, end [s of the profile], target [m]): mean x_pst over the
    hold's last 30 % minus its target; ``offset`` [s]: profile time 0 in ``t``."""
    out = []
    for t0, t1, target in holds:
        m = (t >= offset + t0 + 0.7 * (t1 - t0)) & (t <= offset + t1)
        out.append(np.mean(x[m]) - target)
    return np.array(out)


def score_holds(raw: dict[str, Any]) -> dict[str, Any]:
    """Hold end errors on the wall clock and offline with the measured delay: beyond 0.3 mm, mean, worst [mm]."""
    out = score_run(raw)
    run = load_run(Path(raw["dir"]))
    _, holds = hold_sequence(raw["seed"])
    t_off, x_off = offline("M0", run.sent, run.window[1], out["delay_ms"] * 1e-3)
    for name, (t, x) in {"rt": (run.t, run.x), "off": (t_off, x_off)}.items():
        e = np.abs(hold_errors(t, x, holds, run.window[0]))
        out.update({f"beyond_{name}": int(np.count_nonzero(e > HOLD_BAND)), f"mean_{name}_mm": 1e3 * float(e.mean()),
                    f"worst_{name}_mm": 1e3 * float(e.max())})
    return out


# ------------------------------------------------------------------ report
def pct(values: Sequence[float], q: float) -> float:
    """Percentile ``q`` of ``values`` (nan for none)."""
    v = [x for x in values if x is not None and not math.isnan(x)]
    return float(np.percentile(v, q)) if v else math.nan


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def print_cells(runs: list[dict[str, Any]], cells: list[Cell]) -> dict[str, dict[str, float]]:
    """The per-cell table (load average: the machine's 1-min figure at each run's end, this loop's
    processes and busy loops included); per-cell summary figures for the targets."""
    print("\n| cell | runs | ratio p50 / p90 / worst | RMS rt / off p50 [mm] | samples/s min / p50 | delay p50 / max "
          "[ms] | plant late p99 p50 / max [ms] | ctl update p99 p50 / max [us] | superseded p50 / max | "
          "CPU plant / ctl p50 [%] | ctl silent runs (duty gap > 150 ms) | client lag p50 / max [ms] | "
          "load average p50 / max | offline with 0.5 ms jitter: worst ratio / runs beyond it |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for cell in cells:
        rs = [r for r in runs if r["cell"] == cell.key and "ratio" in r]
        if not rs:
            continue

        def col(k: str, rs: list[dict[str, Any]] = rs) -> list[float]:
            return [r.get(k, math.nan) for r in rs]
        ratio = col("ratio")
        s = {"p50": pct(ratio, 50), "p90": pct(ratio, 90), "worst": max(ratio), "rate_min": min(col("samples_per_s")),
             "cpu_plant": pct([r["cpu"]["plant"] for r in rs], 50),
             "cpu_ctl": pct([r["cpu"]["controller"] for r in rs], 50)}
        summary[cell.key] = s
        print(f"| {cell.label} | {len(rs)} | {s['p50']:.3f} / {s['p90']:.3f} / {s['worst']:.3f} | "
              f"{pct(col('rms_rt'), 50) * 1e3:.3f} / {pct(col('rms_off'), 50) * 1e3:.3f} | "
              f"{s['rate_min']:.0f} / {pct(col('samples_per_s'), 50):.0f} | "
              f"{pct(col('delay_ms'), 50):.0f} / {max(col('delay_max_ms')):.0f} | "
              f"{pct(col('late_p99'), 50):.3f} / {pct(col('late_p99'), 100):.3f} | "
              f"{pct(col('cost_p99'), 50):.0f} / {pct(col('cost_p99'), 100):.0f} | "
              f"{pct(col('superseded'), 50):.0f} / {pct(col('superseded'), 100):.0f} | "
              f"{s['cpu_plant']:.1f} / {s['cpu_ctl']:.1f} | {sum(g > SILENT for g in col('duty_gap_ms'))} | "
              f"{pct(col('client_lag_p50_ms'), 50):.2f} / {pct(col('client_lag_p50_ms'), 100):.2f} | "
              f"{pct(col('load_avg'), 50):.1f} / {max(col('load_avg')):.1f} | "
              f"{max(col('spread')):.3f} / {sum(r['ratio'] > r['spread'] for r in rs)} |")
    return summary


def print_targets(summary: dict[str, dict[str, float]], baseline: list[float]) -> None:
    """PASS/MISS of issue 20's targets on the cells measured."""
    print("\ntargets:")
    for key, s in summary.items():
        cell = Cell.parse(key)
        if cell.priority:
            print(f"  {cell.label}: worst {s['worst']:.3f} <= 1.1x {verdict(s['worst'] <= 1.1)}; "
                  f"fewest samples/s outside {s['rate_min']:.0f} >= 990 {verdict(s['rate_min'] >= 990)}")
        elif cell.load == 0:
            print(f"  {cell.label}: worst {s['worst']:.3f} <= 1.15x {verdict(s['worst'] <= 1.15)}")
        elif cell.load == 1:
            print(f"  {cell.label}: median {s['p50']:.3f} <= 1.3x {verdict(s['p50'] <= 1.3)}")
    base = ", ".join(f"{b:.1f} %" for b in baseline) or "not measured"
    print(f"  cost (quiet, priority on; bare 1 kHz loop with 3 publishes, deadline thread: {base}):")
    for model, limit in (("M1", 25.0), ("M0", 35.0)):
        s = summary.get(f"0:{model}:on")
        if s:
            print(f"    plant {model} {s['cpu_plant']:.1f} % <= {limit:g} % {verdict(s['cpu_plant'] <= limit)}; "
                  f"controller {s['cpu_ctl']:.1f} % <= 15 % {verdict(s['cpu_ctl'] <= 15.0)}")


def print_holds(h: dict[str, Any]) -> None:
    """Wall clock against offline on the held set-point sequence, with the targets."""
    print(f"\nholds (60 targets, M0, priority on, nothing beside; delay {h['delay_ms']:.0f} ms, {h['dir']}):")
    for name, label in (("rt", "wall clock"), ("off", "offline")):
        print(f"  {label:10s}: {h[f'beyond_{name}']} holds beyond 0.3 mm, mean end error {h[f'mean_{name}_mm']:.3f} mm,"
              f" worst {h[f'worst_{name}_mm']:.3f} mm")
    diff = abs(h["mean_rt_mm"] - h["mean_off_mm"])
    print(f"  targets: beyond {h['beyond_rt']} <= {h['beyond_off']} + 2 {verdict(h['beyond_rt'] <= h['beyond_off'] + 2)}"
          f"; mean end error within 0.03 mm of offline's ({diff:.3f}) {verdict(diff <= 0.03)}")


def report(record: dict[str, Any], cells: list[Cell]) -> None:
    """Print everything of a scored record."""
    runs = [r for r in record["runs"] if r.get("kind") == "cells"]
    summary = print_cells(runs, cells)
    if summary:
        print_targets(summary, record["meta"].get("baseline", []))
    for r in runs:
        if r.get("ratio", 0.0) > WORSE:
            print(f"  worse than {WORSE}x offline: {r['cell']} seed {r['seed']} ratio {r['ratio']:.3f}, bag {r['dir']}/bag; "
                  f"longest duty gap {r['duty_gap_ms']:.0f} ms, joint-state gap {r['joint_gap_ms']:.0f} ms at the client")
    for r in record["runs"]:
        if r.get("kind") == "holds" and "beyond_rt" in r:
            print_holds(r)


# ------------------------------------------------------------------ main
def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    doc = __doc__ or ""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--runs", type=int, default=10, help="runs per cell (0: none)")
    ap.add_argument("--models", nargs="+", default=["M1", "M0"])
    ap.add_argument("--loads", nargs="+", type=int, default=[0, 1, 2], choices=[0, 1, 2], help="busy loops beside")
    ap.add_argument("--priority", nargs="+", default=["on", "off"], choices=["on", "off"])
    ap.add_argument("--cells", nargs="+", default=None, metavar="LOAD:MODEL:on|off", help="exactly these cells")
    ap.add_argument("--seed", type=int, default=0, help="run i replays profile seed*1000+i")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "bench_realtime_load")
    ap.add_argument("--holds", action="store_true", help="also the held set-point sequence")
    ap.add_argument("--analyse", type=Path, default=None, metavar="DIR", help="only score and print DIR's runs")
    ap.add_argument("--client", type=Path, default=None, help=argparse.SUPPRESS)
    return ap.parse_args(argv)


def cells_of(args: argparse.Namespace) -> list[Cell]:
    if args.cells:
        return [Cell.parse(k) for k in args.cells]
    return [Cell(load, model, prio == "on") for load in args.loads for model in args.models for prio in args.priority]


def measure(args: argparse.Namespace, cells: list[Cell], path: Path) -> dict[str, Any]:
    """The holds, then every run of every cell (run by run, cells interleaved), between two bare-loop
    baselines; the record."""
    lock = MeasureLock()
    lock.take()
    baseline = [bare_timer("thread")["cpu"]]
    record: dict[str, Any] = {"meta": {"seed": args.seed, "cells": [c.key for c in cells], "baseline": baseline},
                              "runs": []}
    jobs = [(-1, Cell(0, "M0", True))] if args.holds else []
    jobs += [(i, cell) for i in range(args.runs) for cell in cells]
    for i, cell in jobs:
        lock.take()
        seed = args.seed * 1000 + i if i >= 0 else args.seed
        profile = random_profile(seed) if i >= 0 else hold_sequence(seed)[0]
        name = f"{cell.key.replace(':', '_')}_run{i}" if i >= 0 else "holds"
        try:
            raw = measure_run(cell, profile, args.out / name)
        except Exception as exc:  # a failed run is a row with its reason, not the end of the benchmark
            raw = {"cell": cell.key, "dir": str(args.out / name), "error": f"{type(exc).__name__}: {exc}"}
        raw.update(kind="cells" if i >= 0 else "holds", seed=seed)
        record["runs"].append(raw)
        path.write_text(json.dumps(record, indent=1))
        print(f"{name}: seed {seed}, plant {raw.get('policy', {}).get('plant', '?')}, late p99 "
              f"{raw.get('late_p99', math.nan):.3f} ms, superseded {raw.get('superseded', math.nan):.0f}, "
              f"CPU plant {raw.get('cpu', {}).get('plant', math.nan):.1f} %{' ' + raw['error'] if 'error' in raw else ''}",
              flush=True)
        lock.turn()
    lock.take()
    baseline.append(bare_timer("thread")["cpu"])
    lock.release()
    return record


def score(record: dict[str, Any]) -> None:
    """Score every measured run in place (offline loops: CPU work, done at nice 19)."""
    os.nice(19)
    for r in record["runs"]:
        if "error" in r:
            continue
        try:
            r.update(score_holds(r) if r["kind"] == "holds" else score_run(r))
        except (OSError, KeyError, IndexError, ValueError) as exc:
            r["score_error"] = f"{type(exc).__name__}: {exc}"
            print(f"{r['dir']}: not scored: {r['score_error']}")


def main() -> None:
    args = parse_args()
    if args.client is not None:
        client_main(args.client)
        return
    if args.analyse is not None:
        path = args.analyse / "runs.json"
        record = json.loads(path.read_text())
        cells = [Cell.parse(k) for k in record["meta"]["cells"]]
    else:
        args.out.mkdir(parents=True, exist_ok=True)
        path, cells = args.out / "runs.json", cells_of(args)
        print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {len(cells)} cells x "
              f"{args.runs} runs{' + holds' if args.holds else ''}; out {args.out}", flush=True)
        record = measure(args, cells, path)
    score(record)
    path.write_text(json.dumps(record, indent=1))
    report(record, cells)


if __name__ == "__main__":
    main()
