"""The offline closed loop's timing model: lockstep bit for bit, delay and jitter, the CLI options."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.cli.closed_loop import run as cli_run
from epc_ros.control import PositionController, run_closed_loop
from epc_ros.control.closed_loop import loop_times
from epc_ros.control.profiles import PROFILES, XRefProfile, clutch_engagement, clutch_ramps
from epc_ros.models import M1, ParameterError
from epc_ros.simulation import Stepper

FIELDS = ("t", "x_set", "x_r", "p_ch", "x_pst", "v_pst", "v_hat", "F_d_hat", "sigma_v", "duty")


def _lockstep_reference(model, controller, profile, t_end, dt=1e-3, noise_p=0.0, noise_x=0.0, seed=0) -> dict:
    """The sample-and-hold loop as run_closed_loop was before delay and jitter (the ROS lockstep
    loop is compared against it): sample at k dt, update, hold the duty until (k+1) dt."""
    rng = np.random.default_rng(seed)
    stepper = Stepper(model)
    n = int(np.floor(t_end / dt + 1e-9)) + 1
    ts = np.arange(n) * dt + 0.0
    out = {k: np.empty(n) for k in FIELDS if k not in ("t", "duty")}
    duty = np.empty((n, 4))
    for k in range(n):
        if k:
            stepper.advance_to(ts[k], duty[k - 1])
        p_ch, x_pst = model.outputs(stepper.x)
        pm = p_ch + (noise_p * rng.standard_normal() if noise_p else 0.0)
        xm = x_pst + (noise_x * rng.standard_normal() if noise_x else 0.0)
        x_set = float(profile(ts[k]))
        if k == 0:
            controller.reset(ts[0], pm, xm)
        duty[k] = controller.update(ts[k], pm, xm, x_set)
        s = controller.last
        out["x_set"][k], out["x_r"][k] = x_set, s.x_r[0]
        out["p_ch"][k], out["x_pst"][k], out["v_pst"][k] = p_ch, x_pst, stepper.x[1]
        out["v_hat"][k], out["F_d_hat"][k], out["sigma_v"][k] = s.v_hat, s.F_d_hat, s.sigma_v
    return {"t": ts, "duty": duty, **out}


@pytest.mark.parametrize("noise", [(0.0, 0.0), (300.0, 3e-6)])
def test_no_delay_no_jitter_is_the_lockstep_loop_bit_for_bit(noise) -> None:
    """delay = jitter = 0 reproduces the plain sample-and-hold loop exactly (also the noise draws)."""
    prof = clutch_engagement()
    ref = _lockstep_reference(M1(), PositionController(), prof, 0.8, noise_p=noise[0], noise_x=noise[1])
    res = run_closed_loop(M1(), PositionController(), prof, 0.8, noise_p=noise[0], noise_x=noise[1],
                          delay=0.0, jitter=0.0)
    for name in FIELDS:
        assert np.array_equal(getattr(res, name), ref[name]), name
    assert np.array_equal(res.t, np.arange(801) * 1e-3)
    assert np.array_equal(res.t_seen, res.t) and np.array_equal(res.t_apply, res.t)


def test_loop_times_follow_the_model() -> None:
    """t_k = k dt; s_k in [t_k, t_k + jitter]; a_k in [t_k + delay, t_k + delay + jitter], a_k >= s_k, monotone."""
    rng = np.random.default_rng(5)
    t, seen, apply = loop_times(5000, 1e-3, 2e-3, 5e-4, rng)
    assert np.array_equal(t, np.arange(5000) * 1e-3)
    assert np.all((seen >= t) & (seen <= t + 5e-4))
    assert np.all((apply >= t + 2e-3) & (apply <= t + 2.5e-3 + 1e-15))
    assert np.all(np.diff(apply) > 0.0) and np.all(np.diff(seen) > 0.0)
    assert np.ptp(seen - t) > 4.5e-4 and np.ptp(apply - t) > 4.5e-4  # the jitter is used
    # delay < jitter: a command never acts before its sample is seen
    t, seen, apply = loop_times(5000, 1e-3, 0.0, 9e-4, rng)
    assert np.all(apply >= seen) and np.all(np.diff(apply) >= 0.0)


def test_delayed_duty_acts_late() -> None:
    """With a 3 ms delay the piston starts moving 3 ms later than in lockstep (same commands)."""
    prof = XRefProfile(np.array([0.0, 0.05]), np.array([0.008, 0.008]))
    a = run_closed_loop(M1(), PositionController(), prof, 0.05)
    b = run_closed_loop(M1(), PositionController(), prof, 0.05, delay=3e-3)
    first = lambda r: int(np.argmax(r.p_ch > r.p_ch[0] + 1.0))  # noqa: E731
    assert first(b) - first(a) == 3
    np.testing.assert_array_equal(b.duty[0], a.duty[0])
    assert np.all(b.p_ch[:first(b)] == b.p_ch[0])


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [({"delay": -1e-3}, "delay"), ({"jitter": 1e-3}, "jitter"), ({"jitter": -1e-4}, "jitter"),
     ({"delay": float("nan")}, "delay"), ({"jitter": float("inf")}, "jitter"), ({"dt": 0.0}, "dt")],
)
def test_bad_timing_is_refused(kwargs, needle) -> None:
    """A negative or non-finite delay/jitter, jitter >= dt or dt <= 0 raise ParameterError naming it."""
    with pytest.raises(ParameterError, match=needle):
        run_closed_loop(M1(), PositionController(), lambda t: 0.0, 0.01, **kwargs)


def test_clutch_ramps_profile_and_csv() -> None:
    """clutch_ramps has the specified knots, is a named profile and equals its committed CSV."""
    from pathlib import Path

    prof = clutch_ramps()
    knots_mm = [(0, 0), (0.1, 0), (0.3, 14), (0.7, 14), (0.8, 8), (1.1, 8), (1.9, 3), (2.2, 3), (2.4, 0), (3.0, 0)]
    np.testing.assert_array_equal(prof.t, [k[0] for k in knots_mm])
    np.testing.assert_allclose(prof.x_ref * 1e3, [k[1] for k in knots_mm], rtol=1e-12)
    assert prof(0.2) == pytest.approx(0.007) and prof(1.5) == pytest.approx(0.0055)
    assert PROFILES["clutch_ramps"]().name == "clutch_ramps"
    committed = XRefProfile.from_csv(Path(__file__).resolve().parents[2] / "launch_scripts/manoeuvres/clutch_ramps.csv")
    assert np.array_equal(committed.t, prof.t) and np.array_equal(committed.x_ref, prof.x_ref)


def test_cli_delay_and_jitter(tmp_path, capsys) -> None:
    """--delay/--jitter run the delayed loop (printed) and change the result; the CSV has the run."""
    out = tmp_path / "r.csv"
    args = ["--model", "M1", "--profile", "clutch_ramps", "--t-end", "0.4", "--no-step"]
    assert cli_run([*args, "--delay", "0.002", "--jitter", "0.0005", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "delay 2 ms, jitter 0.5 ms" in text and "RMS |x_pst - x_r|" in text
    delayed = np.loadtxt(out, delimiter=",", skiprows=1)
    assert cli_run([*args, "--out", str(out)]) == 0
    lockstep = np.loadtxt(out, delimiter=",", skiprows=1)
    assert delayed.shape == lockstep.shape and not np.array_equal(delayed, lockstep)


@pytest.mark.parametrize(
    ("extra", "needle"),
    [(["--delay", "-0.001"], "--delay"), (["--delay", "nan"], "--delay"), (["--jitter", "inf"], "--jitter"),
     (["--jitter", "0.001"], "--jitter must be < --dt"), (["--jitter", "0.002", "--dt", "0.002"], "--jitter"),
     (["--delay", "soon"], "--delay")],
)
def test_cli_bad_delay_or_jitter_is_one_error_line(extra, needle, capsys) -> None:
    """Bad --delay/--jitter: exit 2 with one error line on stderr naming the option."""
    with pytest.raises(SystemExit) as exc:  # argparse's own errors exit directly
        raise SystemExit(cli_run(["--model", "M1", "--no-step", "--t-end", "0.01", *extra]))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and needle in err and err.startswith("epc-closed-loop: error:")
