#!/usr/bin/env python3
"""Benchmark (not a pytest test): the real-time loop against its offline design, in one run.

For each model (default M1 and M0) the ``clutch_ramps`` profile runs on the wall clock:
plant (1 kHz, ``clock_mode:=node``), controller, evaluator and replay as subprocesses, and an
outside rclpy subscriber counting ``/epc/x_pst``. Printed per model:

- RMS |x_pst - x_ref| of the recording against the offline closed loop on the same profile,
  undelayed and with 2 ms delay / 0.5 ms jitter (``run_closed_loop``);
- plant: messages/s seen outside, lateness p50/p99/max and overruns (its shutdown log), CPU
  [% of one core] over the profile; controller: update cost p50/p99 and CPU; evaluator CPU;
- in the same run, a bare 1 kHz loop with three publishes (an rclpy timer under
  SingleThreadedExecutor and under EventsExecutor; a thread on absolute deadlines as the
  plant steps) as the baseline an rclpy node cannot beat;
- the lockstep closed loop of the main job (M0, ``clutch_engagement``, all four nodes): its
  real-time factor (simulated s per wall s) from the plant's log, ``--lockstep-runs`` times,
  alternating with the baseline in the same run: ``epc-loop`` with DDS carrying the messages
  between its nodes and publishing synchronously (as before its in-process delivery), and with
  ``--against REV`` the ``epc_ros`` of git revision REV (before/after a change, same load).

    python test/benchmarks/bench_realtime.py [--models M1 M0] [--skip-lockstep] [--lockstep-runs N]
        [--preview SECONDS] [--against REV]

``--preview T``: the same with set-point preview (controller ``t_preview:=T``, replay ``preview:=T``).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from tempfile import TemporaryDirectory

ROOT = Path(__file__).resolve().parents[2]
TICK = 1e-3


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process [s]."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bare_timer(kind: str, seconds: float = 5.0) -> dict[str, float]:
    """A bare 1 kHz loop with three Float64 publishes in its own process: rate and CPU.

    ``kind``: ``single`` / ``events`` (an rclpy timer under SingleThreadedExecutor /
    EventsExecutor) or ``thread`` (a thread on absolute deadlines, the plant's way, beside an
    EventsExecutor).
    """
    code = f"""
import threading, time, rclpy
from rclpy.node import Node
from std_msgs.msg import Float64
from epc_ros.nodes.qos import QOS
rclpy.init()
node = Node("bench_bare_{kind}")
pubs = [node.create_publisher(Float64, f"/bench/out{{i}}", QOS) for i in range(3)]
n = [0]
def tick():
    n[0] += 1
    for p in pubs:
        p.publish(Float64(data=1.0))
def loop():
    k, t0 = 0, time.monotonic()
    while True:
        k += 1
        wait = t0 + k * {TICK} - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        tick()
if "{kind}" == "single":
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor()
else:
    from rclpy.experimental import EventsExecutor
    ex = EventsExecutor()
if "{kind}" == "thread":
    threading.Thread(target=loop, daemon=True).start()
else:
    node.create_timer({TICK}, tick)
ex.add_node(node)
end = time.monotonic() + 1.0
while time.monotonic() < end:
    ex.spin_once(timeout_sec=0.05)
n0, c0, w0 = n[0], time.process_time(), time.monotonic()
while time.monotonic() < w0 + {seconds}:
    ex.spin_once(timeout_sec=0.05)
print((n[0] - n0) / (time.monotonic() - w0), 100 * (time.process_time() - c0) / (time.monotonic() - w0))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    return {"rate_hz": float(out[0]), "cpu": float(out[1])}


def log_figures(text: str) -> dict[str, float]:
    """Figures from the plant's and the controller's shutdown log lines (lateness [ms], update cost [us],
    sample and step counts)."""
    out: dict[str, float] = {}
    m = re.search(r"step timing: \d+ steps, lateness p50 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms, "
                  r"(\d+) overruns, (\d+) dropped", text)
    if m:
        out.update(late_p50=float(m[1]), late_p99=float(m[2]), late_max=float(m[3]),
                   overruns=float(m[4]), dropped=float(m[5]))
    m = re.search(r"update cost p50 ([\d.]+) ms, p99 ([\d.]+) ms", text)
    if m:
        out.update(cost_p50=1e3 * float(m[1]), cost_p99=1e3 * float(m[2]))
    m = re.search(r"(\d+) samples answered, (\d+) superseded", text)
    if m:
        out.update(answered=float(m[1]), superseded=float(m[2]))
    m = re.search(r"published (\d+) steps", text)
    if m:
        out.update(published=float(m[1]))
    return out


def realtime_case(model: str, tmp: Path, preview: float = 0.0) -> dict[str, float]:
    """clutch_ramps on the wall clock; the figures of one model (``preview`` [s]: set-point preview)."""
    from epc_ros import topics
    from epc_ros.control import clutch_ramps
    from epc_ros.evaluation import tracking
    from epc_ros.io.bag_read import read_bag
    from epc_ros.testing import EpcGraph

    profile = clutch_ramps()
    csv = tmp / "clutch_ramps.csv"
    profile.to_csv(csv)
    bag = tmp / f"rt_{model}"
    with EpcGraph() as g:
        probe = g.probe(record=[topics.X_PST])
        ev = g.spawn("evaluator", {"bag": str(bag)})
        ctl = g.spawn("controller", {"t_preview": preview} if preview > 0.0 else {})
        plant = g.spawn("plant", {"model": model, "wait_for_subscribers": 3, "start_delay": 1.5})
        assert g.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=60), "plant did not start"
        replay = g.spawn("replay", {"file": str(csv), "wait_for_subscribers": 2, "start_delay": 1.0,
                                    **({"preview": preview} if preview > 0.0 else {})})
        n0 = probe.count(topics.X_PST)
        c0 = {name: cpu_seconds(p.pid) for name, p in (("plant", plant), ("controller", ctl), ("evaluator", ev))}
        w0 = time.monotonic()
        replay.wait(timeout=120)
        wall = time.monotonic() - w0
        rate = (probe.count(topics.X_PST) - n0) / wall
        cpu = {name: 100 * (cpu_seconds(p.pid) - c0[name]) / wall
               for name, p in (("plant", plant), ("controller", ctl), ("evaluator", ev))}
        time.sleep(0.3)
        logs = ""
        for proc in (plant, ctl, ev):
            g.stop(proc)
            logs += proc.stdout.read()
    rec = read_bag(bag, only=(topics.X_REF, topics.X_PST))
    rms = tracking(rec.times[topics.X_REF] * 1e-9, rec.values[topics.X_REF],
                   rec.times[topics.X_PST] * 1e-9, rec.values[topics.X_PST], duration=profile.t_end).rms_error
    return {"rms_rt": rms, "rate": rate, **{f"cpu_{k}": v for k, v in cpu.items()}, **log_figures(logs)}


def offline_rms(model: str, preview: float = 0.0) -> tuple[float, float]:
    """RMS |x_pst - x_set| offline on clutch_ramps: undelayed, and 2 ms delay / 0.5 ms jitter."""
    from epc_ros.control import ControllerParams, PositionController, clutch_ramps, figures, run_closed_loop
    from epc_ros.models import make_model

    profile = clutch_ramps()
    out = []
    for delay, jitter in ((0.0, 0.0), (2e-3, 0.5e-3)):
        res = run_closed_loop(make_model(model), PositionController(ControllerParams(t_preview=preview)), profile,
                              profile.t_end,
                              delay=delay, jitter=jitter)
        out.append(figures(res).rms_error_set)
    return out[0], out[1]


DDS_ONLY_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com"><profiles><participant profile_name="p" is_default_profile="true"/></profiles></dds>
"""
"""A Fast DDS profile of the user's: epc-loop then leaves in-process delivery to DDS (epc_ros.nodes.intra)."""


def lockstep_factor(dds_only: bool = False, tree: Path | None = None) -> tuple[float, float]:
    """Main job's lockstep closed loop (M0, clutch_engagement): (real-time factor, chi).

    ``dds_only``: the baseline, epc-loop as before its in-process delivery: DDS carries the
    messages between the composed nodes too, and publishes synchronously. ``tree``: the
    ``epc_ros`` below it runs (default: this one)."""
    from epc_ros.testing import free_domain_id

    with TemporaryDirectory() as tmp:
        offline = Path(tmp) / "offline.csv"
        env = {**os.environ, "ROS_DOMAIN_ID": str(free_domain_id()), "PYTHONPATH": str(tree or ROOT)}
        if dds_only:
            profile = Path(tmp) / "dds_only.xml"
            profile.write_text(DDS_ONLY_PROFILE)
            env.update(FASTDDS_DEFAULT_PROFILES_FILE=str(profile), RMW_FASTRTPS_PUBLICATION_MODE="SYNCHRONOUS")
        subprocess.run(["epc-closed-loop", "--model", "M0", "--no-step", "--out", str(offline)],
                       check=True, capture_output=True, env=env)
        res = subprocess.run([str(ROOT / "launch_scripts" / "closed_loop.sh"), "-m", "M0", "-o",
                              str(Path(tmp) / "bag"), "-r", str(offline)],
                             capture_output=True, text=True, env=env)
    text = res.stdout + res.stderr
    m = re.search(r"\(([\d.]+)x real time\)", text)
    chi = re.search(r"chi=([\d.e+-]+)", text)
    return (float(m[1]) if m else float("nan")), (float(chi[1]) if chi else float("nan"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", nargs="*", default=["M1", "M0"], help="real-time cases (none: only the lockstep)")
    ap.add_argument("--skip-lockstep", action="store_true")
    ap.add_argument("--lockstep-runs", type=int, default=3, metavar="N", help="lockstep runs of each kind")
    ap.add_argument("--preview", type=float, default=0.0, metavar="SECONDS", help="set-point preview (0: off)")
    ap.add_argument("--against", metavar="REV", help="lockstep: also the epc_ros of this git revision")
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    labels = {"single": "rclpy timer, SingleThreadedExecutor", "events": "rclpy timer, EventsExecutor",
              "thread": "deadline thread + EventsExecutor"}
    for kind, label in labels.items():
        b = bare_timer(kind)
        print(f"bare 1 kHz loop, 3 publishes, {label:38s}: {b['rate_hz']:7.1f} Hz, CPU {b['cpu']:5.1f} %")
    with TemporaryDirectory() as tmp:
        for model in args.models:
            rms0, rms_d = offline_rms(model, args.preview)
            r = realtime_case(model, Path(tmp), args.preview)
            pv = f", preview {args.preview * 1e3:g} ms" if args.preview > 0.0 else ""
            print(f"\n{model} on clutch_ramps, real time (1 kHz, wall clock){pv}:")
            print(f"  RMS |x_pst - x_ref|: real time {r['rms_rt'] * 1e3:.3f} mm; offline {rms0 * 1e3:.3f} mm, "
                  f"offline with 2 ms delay + 0.5 ms jitter {rms_d * 1e3:.3f} mm")
            print(f"  plant: {r['rate']:.1f} msg/s seen outside; lateness p50 {r.get('late_p50', float('nan')):.3f} "
                  f"p99 {r.get('late_p99', float('nan')):.3f} max {r.get('late_max', float('nan')):.3f} ms; "
                  f"{r.get('overruns', float('nan')):.0f} overruns, {r.get('dropped', float('nan')):.0f} dropped; "
                  f"CPU {r['cpu_plant']:.1f} %")
            print(f"  controller: update p50 {r.get('cost_p50', float('nan')):.0f} us, p99 "
                  f"{r.get('cost_p99', float('nan')):.0f} us; CPU {r['cpu_controller']:.1f} %")
            print(f"  evaluator: CPU {r['cpu_evaluator']:.1f} %")
    if not args.skip_lockstep:
        print("\nlockstep main job (M0, clutch_engagement, 2201 steps), real-time factor and chi against the "
              "offline loop, alternating:")
        with TemporaryDirectory() as tmp:
            kinds: list[tuple[bool, Path | None, str]] = [(False, None, "epc-loop (in-process delivery, asynchronous DDS)")]
            if args.against:
                from bench_controller import _extract  # the same git archive of epc_ros

                kinds.append((False, _extract(args.against, Path(tmp)), f"epc-loop of {args.against}"))
            kinds.append((True, None, "baseline: DDS between the composed nodes, synchronous"))
            for _ in range(args.lockstep_runs):
                for dds_only, tree, label in kinds:
                    rtf, chi = lockstep_factor(dds_only, tree)
                    print(f"  {label:52s}: {rtf:.2f}x real time, chi {chi:.2g}", flush=True)
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
