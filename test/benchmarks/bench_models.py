"""Benchmark: M0/M1/M2 speed (real-time factors, plant cost per 1 ms step, start-up).

Prints, in one run:

1. **Long schedule** (the reference clutch cycle repeated ``--cycles`` times, output every
   10 ms), in-process after a warm-up (start-up excluded): wall time and real-time factor
   of ours, against the baseline ``scipy.integrate.solve_ivp`` (Radau, frozen-mode Jacobian
   from the model's own ``jac``, split at the schedule's breakpoints) on the same
   equations, with a wall budget per run.
2. **epc-sim** as an outside client times it, on the cycle repeated ``--sim-cycles`` times:
   the process's wall time minus that of a start-up run on a 1-row schedule, median of
   ``--repeat`` (this includes writing the CSV).
3. **Plant cost per 1 ms step**: the per-call cost of ``Stepper.advance_to`` over 1 ms
   steps with the inputs changing every step, as the plant node uses it: the duty cycles
   of ``run_closed_loop(model, PositionController(), clutch_ramps(), 3.0)`` replayed
   through a fresh Stepper, ``advance_to(t[k], duty[k-1])`` per step.
   "Before" (here and for the long schedule's real-time factor) is the same measurement on
   the pure-Python stepper of commit ``--before``, extracted with ``git archive`` and run in
   a fresh process, if git has it (else figures recorded on that commit).
4. **Start-up**: cold (empty numba cache: compile) and warm (cached) time to import and
   run a first short simulation of each model, in fresh processes.
5. Accuracy of ours and the baseline on one cycle against a tight run.

Run: ``python test/benchmarks/bench_models.py [--cycles 10] [--sim-cycles 200] [--repeat 3] [--budget 60]``.
Targets (issue 9): M0 >= 50x, M1 >= 1000x, M2 >= 1000x real time on a long schedule.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core, as the targets say
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, reference_clutch_cycle, simulate

MODELS = ("M0", "M1", "M2")
TARGET_RTF = {"M0": 50.0, "M1": 1000.0, "M2": 1000.0}
ROOT = Path(__file__).resolve().parents[2]
BEFORE_REV = "8b45d52"  # the last commit with the pure-Python (numpy) stepper
# Measured at BEFORE_REV on this machine (load average ~2 on 2 cores), used when git cannot
# provide that tree: per-call advance_to cost [us] (mean, p99) and long-schedule RTF.
BEFORE_RECORDED = {
    "M0": {"mean": 431.0, "p99": 4451.0, "rtf": 7.9},
    "M1": {"mean": 88.0, "p99": 283.0, "rtf": 38.9},
    "M2": {"mean": 61.5, "p99": 121.0, "rtf": 35.6},
}


class BudgetExceeded(Exception):
    pass


def long_schedule(cycles: int) -> DutySchedule:
    """The reference clutch cycle repeated ``cycles`` times (each cycle's rows shifted)."""
    one = reference_clutch_cycle()
    T = one.t_end
    rows = [(t + c * T, *d) for c in range(cycles) for t, d in zip(one.t, one.duty) if t < T]
    rows.append((cycles * T, *one.duty[-1]))
    return DutySchedule.from_rows(rows)


def baseline(model, schedule, t_end: float, budget: float, dt_out: float) -> dict:
    """solve_ivp(Radau) segment by segment, the mode frozen at each evaluation's state and
    the model's Jacobian for that mode; returns figures and the outputs on the grid."""
    x = model.initial_state()
    grid = np.arange(int(round(t_end / dt_out)) + 1) * dt_out
    p_out, x_out, nfev, reached, status = [], [], 0, 0.0, "ok"
    start = time.perf_counter()
    scale = np.asarray(model.atol)
    for a, b, u in schedule.segments(t_end):
        def f(t, y, u=u):
            if time.perf_counter() - start > budget:
                raise BudgetExceeded(t)
            return model.rhs(y, u, model.mode(y, u))

        def jac(t, y, u=u):
            return model.jac(y, u, model.mode(y, u))

        t_eval = grid[(grid >= a) & (grid < b)] if b < t_end else grid[(grid >= a)]
        try:
            sol = solve_ivp(f, (a, b), x, method="Radau", t_eval=t_eval, rtol=1e-4, atol=scale, jac=jac)
        except BudgetExceeded as exc:
            reached, status = float(exc.args[0]), f"budget of {budget:.0f} s exhausted"
            break
        except Exception as exc:  # a failing baseline is a result
            status = f"failed: {type(exc).__name__}: {exc}"
            break
        nfev += sol.nfev
        if not sol.success:
            reached, status = float(sol.t[-1]), f"failed: {sol.message}"
            break
        x = sol.y[:, -1]
        outs = np.array([model.outputs(c) for c in sol.y.T]).reshape(-1, 2)
        p_out.append(outs[:, 0])
        x_out.append(outs[:, 1])
        reached = b
    wall = time.perf_counter() - start
    return {
        "wall": wall, "reached": reached, "status": status, "nfev": nfev,
        "p_ch": np.concatenate(p_out) if p_out else np.zeros(0),
        "x_pst": np.concatenate(x_out) if x_out else np.zeros(0),
    }


# The plant's use: per-call cost of advance_to over 1 ms steps in closed loop. Runs as is
# in a subprocess on the old tree too (same public API).
PLANT_COST = r"""
import json, sys, time
import numpy as np
from epc_ros.control import PositionController, clutch_ramps, run_closed_loop
from epc_ros.models import make_model
from epc_ros.simulation import Stepper
out = {}
for name in sys.argv[1:]:
    r = run_closed_loop(make_model(name), PositionController(), clutch_ramps(), 3.0)
    st = Stepper(make_model(name))
    st.advance_to(1e-6, r.duty[0])  # warm: any loading happens outside the timed calls
    st = Stepper(make_model(name))
    dts = np.empty(len(r.t) - 1)
    for k in range(1, len(r.t)):
        t0 = time.perf_counter()
        st.advance_to(r.t[k], r.duty[k - 1])
        dts[k - 1] = time.perf_counter() - t0
    dts *= 1e6
    out[name] = {"mean": float(dts.mean()), "p50": float(np.median(dts)), "p99": float(np.percentile(dts, 99)),
                 "max": float(dts.max()), "steps_per_call": st.n_steps / dts.size}
json.dump(out, sys.stdout)
"""

STARTUP = r"""
import time
t0 = time.perf_counter()
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, simulate
s = DutySchedule.from_rows([(0, 1, 1, 0, 0), (0.01, 0, 0, 1, 1), (0.02, 0, 0, 0, 0)])
for name in ("M0", "M1", "M2"):
    simulate(make_model(name), s)
print(time.perf_counter() - t0)
"""


def _python(code: str, *args: str, env: dict | None = None, pythonpath: str | None = None) -> str:
    e = {**os.environ, **(env or {})}
    if pythonpath:
        e["PYTHONPATH"] = pythonpath
    return subprocess.run([sys.executable, "-c", code, *args], env=e, check=True, capture_output=True,
                          text=True, cwd=pythonpath or ROOT).stdout


LONG_RTF = r"""
import json, sys
import numpy as np
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, simulate
sched = DutySchedule.from_csv(sys.argv[1])
repeat = int(sys.argv[2])
out = {}
for name in sys.argv[3:]:
    model = make_model(name)
    simulate(model, sched, t_end=0.01)  # start-up outside the timing
    walls = sorted(simulate(model, sched, dt_out=1e-2).wall_time for _ in range(repeat))
    out[name] = sched.t_end / walls[len(walls) // 2]
json.dump(out, sys.stdout)
"""


@contextmanager
def before_tree(rev: str):
    """The package as of commit ``rev`` in a temporary folder (None if git cannot provide it)."""
    with tempfile.TemporaryDirectory(prefix="epc-before-") as tmp:
        try:
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "epc_ros"], check=True,
                                     capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        except (subprocess.CalledProcessError, OSError):
            yield None
            return
        yield tmp


def run_json(code: str, *args: str, tree: str | None = None) -> dict | None:
    """``code`` in a fresh process (on ``tree`` if given); its JSON output, None on failure."""
    try:
        return json.loads(_python(code, *args, pythonpath=tree))
    except (subprocess.CalledProcessError, OSError, json.JSONDecodeError):
        return None


def epc_sim_time(name: str, duty_csv: Path, tiny_csv: Path, repeat: int) -> tuple[float, float]:
    """(median wall of epc-sim on duty_csv, median start-up: epc-sim on a 1-row schedule) [s]."""
    exe = str(Path(sys.executable).with_name("epc-sim"))

    def wall(csv: Path, t_end: list[str]) -> float:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run([exe, "--model", name, "--duty", str(csv), "--dt-out", "0.01",
                            "--out", str(Path(tmp) / "o.csv"), *t_end], check=True, capture_output=True)
            return time.perf_counter() - t0

    runs = sorted(wall(duty_csv, []) for _ in range(repeat))
    starts = sorted(wall(tiny_csv, ["--t-end", "0.01"]) for _ in range(repeat))
    return runs[len(runs) // 2], starts[len(starts) // 2]


def startup(repeat: int) -> tuple[float, float]:
    """(cold, warm) [s]: a fresh process importing and running M0/M1/M2 once, with an empty
    numba cache (everything compiled) and then with the cache that run left."""
    with tempfile.TemporaryDirectory(prefix="epc-numba-cache-") as cache:
        env = {"EPC_ROS_CACHE_DIR": cache}
        cold = float(_python(STARTUP, env=env))
        warm = sorted(float(_python(STARTUP, env=env)) for _ in range(repeat))[repeat // 2]
    return cold, warm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=10, help="reference cycles in the long schedule")
    ap.add_argument("--sim-cycles", type=int, default=200,
                    help="reference cycles in epc-sim's schedule (long enough to dwarf start-up noise)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure, median taken")
    ap.add_argument("--budget", type=float, default=60.0, help="wall budget per baseline run [s]")
    ap.add_argument("--before", default=BEFORE_REV, help="commit of the 'before' stepper")
    ap.add_argument("--skip-baseline", action="store_true", help="no solve_ivp runs")
    args = ap.parse_args()
    sched = long_schedule(args.cycles)
    T = sched.t_end
    dt_out = 1e-2
    with tempfile.TemporaryDirectory() as tmp, before_tree(args.before) as tree:
        csv = Path(tmp) / "long.csv"
        sched.to_csv(csv)
        rtf_before = run_json(LONG_RTF, str(csv), str(args.repeat), *MODELS, tree=tree) if tree else None
        cost_before = run_json(PLANT_COST, *MODELS, tree=tree) if tree else None
    measured = rtf_before is not None and cost_before is not None
    before_source = (f"pure-Python stepper of {args.before}, measured now in fresh processes" if measured
                     else f"pure-Python stepper, recorded on {BEFORE_REV} (git tree unavailable)")
    if not measured:
        rtf_before = {m: BEFORE_RECORDED[m]["rtf"] for m in MODELS}
        cost_before = BEFORE_RECORDED

    print(f"long schedule: reference clutch cycle x {args.cycles} = {T:.0f} s simulated, output every "
          f"{dt_out * 1e3:.0f} ms, one thread; median of {args.repeat}; before: {before_source}")
    print(f"{'model':5} | {'ours wall':>9} {'RTF':>8} {'steps':>6} {'rej':>5} {'events':>6} | "
          f"{'Radau+frozen J':>14} {'RTF':>7} {'reached':>8} | {'speed-up':>8} | {'before':>7} | target")
    for name in MODELS:
        model = make_model(name)
        simulate(model, reference_clutch_cycle(), t_end=0.01)  # start-up (cache load) outside the timing
        runs = sorted((simulate(model, sched, dt_out=dt_out) for _ in range(args.repeat)), key=lambda r: r.wall_time)
        ours = runs[len(runs) // 2]
        rtf = T / ours.wall_time
        s = ours.solver_stats
        if args.skip_baseline:
            base = {"wall": float("nan"), "reached": 0.0, "status": "skipped"}
        else:
            base = baseline(model, sched, T, args.budget, dt_out)
        brtf = base["reached"] / base["wall"] if base["reached"] else float("nan")
        target = TARGET_RTF[name]
        verdict = f">= {target:g}x " + ("met" if rtf >= target else "MISSED")
        print(f"{name:5} | {ours.wall_time:8.3f}s {rtf:7.0f}x {s['steps']:6d} {s['rejected']:5d} {s['events']:6d} | "
              f"{base['wall']:13.2f}s {brtf:6.1f}x {base['reached']:7.2f}s | {rtf / brtf:7.0f}x | "
              f"{rtf_before[name]:6.1f}x | {verdict}")
        if base["status"] != "ok":
            print(f"      baseline: {base['status']} (t = {base['reached']:.3f} s reached)")

    sim_sched = long_schedule(args.sim_cycles)
    print(f"\nepc-sim on the reference cycle x {args.sim_cycles} = {sim_sched.t_end:.0f} s (CSV in, CSV out every "
          f"10 ms), process wall minus start-up (epc-sim on a 1-row schedule), median of {args.repeat}:")
    with tempfile.TemporaryDirectory() as tmp:
        duty_csv, tiny_csv = Path(tmp) / "long.csv", Path(tmp) / "tiny.csv"
        sim_sched.to_csv(duty_csv)
        DutySchedule.from_rows([(0.0, 0, 0, 0, 0)]).to_csv(tiny_csv)
        for name in MODELS:
            wall, start = epc_sim_time(name, duty_csv, tiny_csv, args.repeat)
            net = wall - start
            rtf = f"{sim_sched.t_end / net:.0f}x real time" if net > 0 else "within start-up noise"
            print(f"  {name}: {wall:.3f} s - start-up {start:.3f} s = {net:.3f} s -> {rtf}")

    print("\nplant cost per 1 ms step (advance_to, closed loop on clutch_ramps, 3 s = 3000 calls) [us]:")
    after = json.loads(_python(PLANT_COST, *MODELS))
    before = cost_before
    print(f"  before: {before_source}")
    for name in MODELS:
        b, a = before[name], after[name]
        print(f"  {name}: before mean {b['mean']:7.1f} p99 {b['p99']:7.1f} | now mean {a['mean']:6.1f} "
              f"p50 {a['p50']:5.1f} p99 {a['p99']:6.1f} max {a['max']:7.1f} ({a['steps_per_call']:.2f} steps/call) "
              f"| {b['mean'] / a['mean']:.0f}x less per step")

    cold, warm = startup(args.repeat)
    print(f"\nstart-up (fresh process: import, then a first 20 ms simulation of M0, M1 and M2): "
          f"cold (empty numba cache, compiles) {cold:.1f} s, warm (cached) {warm:.2f} s")

    one = reference_clutch_cycle()
    print("\naccuracy on one cycle, max error against a tight run (rtol 1e-7, h_max 0.1 ms), both at rtol 1e-4:")
    for name in MODELS:
        model = make_model(name)
        ours = simulate(model, one)
        tight = simulate(model, one, rtol=1e-7, h_max=1e-4)
        line = (f"  {name}: ours {np.max(np.abs(ours.p_ch - tight.p_ch)):7.1f} Pa "
                f"{np.max(np.abs(ours.x_pst - tight.x_pst)) * 1e6:6.2f} um")
        if not args.skip_baseline:
            base = baseline(model, one, one.t_end, args.budget, 1e-3)
            n = base["p_ch"].size
            if n:
                line += (f" | Radau+frozen J {np.max(np.abs(base['p_ch'] - tight.p_ch[:n])):7.1f} Pa "
                         f"{np.max(np.abs(base['x_pst'] - tight.x_pst[:n])) * 1e6:6.2f} um")
            if base["status"] != "ok":
                line += f" ({base['status']} at {base['reached']:.3f} s)"
        print(line)


if __name__ == "__main__":
    main()
