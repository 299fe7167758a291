"""Benchmark: wall time and real-time factor of M0/M1/M2 on the reference clutch cycle.

Baseline, measured in the same run on the same equations: ``scipy.integrate.solve_ivp``
with Radau and scipy's own finite-difference Jacobian, the model's discrete mode taken
from the state at every evaluation (what a plain ODE formulation does). The baseline
gets a wall-time budget; if it runs out, the simulated time it reached is reported.

Run: ``python test/benchmarks/bench_models.py [--repeat 3] [--budget 120]``.
Targets (issue 2): M0 >= 2x and M1 >= 50x faster than real time, one core.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one core, as the target says
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from epc_ros.models import make_model  # noqa: E402
from epc_ros.simulation import reference_clutch_cycle, simulate  # noqa: E402

TARGET_RTF = {"M0": 2.0, "M1": 50.0}


class BudgetExceeded(Exception):
    pass


def baseline(model, schedule, t_end: float, budget: float) -> dict:
    """solve_ivp(Radau, FD Jacobian) segment by segment; returns figures and the trace."""
    x = model.initial_state()
    grid = np.arange(int(round(t_end / 1e-3)) + 1) * 1e-3
    p_out, x_out, nfev, reached, status = [], [], 0, 0.0, "ok"
    start = time.perf_counter()
    scale = np.asarray(model.atol)

    for a, b, u in schedule.segments(t_end):
        def f(t, y, u=u):
            if time.perf_counter() - start > budget:
                raise BudgetExceeded(t)
            return model.rhs(y, u, model.mode(y, u))

        t_eval = grid[(grid >= a) & (grid < b)] if b < t_end else grid[(grid >= a)]
        try:
            sol = solve_ivp(f, (a, b), x, method="Radau", t_eval=t_eval, rtol=1e-4, atol=scale)
        except BudgetExceeded as exc:
            reached, status = float(exc.args[0]), f"budget of {budget:.0f} s exhausted"
            break
        nfev += sol.nfev
        if not sol.success:
            reached, status = float(sol.t[-1]), f"failed: {sol.message}"
            break
        x = sol.y[:, -1]
        outs = np.array([model.outputs(c) for c in sol.y.T])
        p_out.append(outs[:, 0])
        x_out.append(outs[:, 1])
        reached = b
    wall = time.perf_counter() - start
    return {
        "wall": wall, "reached": reached, "status": status, "nfev": nfev,
        "p_ch": np.concatenate(p_out) if p_out else np.zeros(0),
        "x_pst": np.concatenate(x_out) if x_out else np.zeros(0),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of ours, best taken")
    ap.add_argument("--budget", type=float, default=120.0, help="wall budget per baseline run [s]")
    args = ap.parse_args()
    schedule = reference_clutch_cycle()
    t_end = schedule.t_end
    rows = []
    for name in ("M0", "M1", "M2"):
        model = make_model(name)
        runs = [simulate(model, schedule) for _ in range(args.repeat)]
        ours = min(runs, key=lambda r: r.wall_time)
        base = baseline(model, schedule, t_end, args.budget)
        tight = simulate(model, schedule, rtol=1e-7, h_max=1e-4)  # accuracy reference
        n = base["p_ch"].size
        err = {
            "ours": (np.max(np.abs(ours.p_ch - tight.p_ch)), np.max(np.abs(ours.x_pst - tight.x_pst))),
            "base": (np.max(np.abs(base["p_ch"] - tight.p_ch[:n])), np.max(np.abs(base["x_pst"] - tight.x_pst[:n])))
            if n else (float("nan"), float("nan")),
        }
        rows.append((name, ours, base, err))

    print(f"reference clutch cycle, {t_end:.1f} s simulated, 1 ms output grid, one thread")
    print(f"{'model':5} | {'ours wall':>9} {'RTF':>7} {'steps':>6} {'rej':>5} {'events':>6} | "
          f"{'Radau+FD wall':>13} {'RTF':>7} {'nfev':>8} {'reached':>8} | target")
    for name, ours, base, err in rows:
        rtf = t_end / ours.wall_time
        brtf = base["reached"] / base["wall"] if base["wall"] else float("nan")
        target = TARGET_RTF.get(name)
        verdict = "-" if target is None else (f">= {target:g}x " + ("met" if rtf >= target else "MISSED"))
        s = ours.solver_stats
        print(f"{name:5} | {ours.wall_time:8.3f}s {rtf:6.1f}x {s['steps']:6d} {s['rejected']:5d} {s['events']:6d} | "
              f"{base['wall']:12.2f}s {brtf:6.2f}x {base['nfev']:8d} {base['reached']:7.3f}s | {verdict}")
        if base["status"] != "ok":
            print(f"      baseline: {base['status']} at t = {base['reached']:.4f} s")
    print("max error against a tight run (rtol 1e-7, h_max 0.1 ms), both at rtol 1e-4:")
    for name, _, base, err in rows:
        (po, xo), (pb, xb) = err["ours"], err["base"]
        print(f"  {name}: ours {po:8.1f} Pa {xo * 1e6:7.2f} um | Radau+FD {pb:8.1f} Pa {xb * 1e6:7.2f} um"
              f" (over the {base['reached']:.3f} s it reached)")
    for name, ours, base, _ in rows:
        if base["wall"] and base["reached"]:
            speed = (base["wall"] / base["reached"]) / (ours.wall_time / t_end)
            print(f"speed-up over the baseline, {name}: {speed:.1f}x (per simulated second)")


if __name__ == "__main__":
    main()
