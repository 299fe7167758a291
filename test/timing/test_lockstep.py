"""Lockstep pairing by counting, with scripted arrival orders (no ROS)."""

from __future__ import annotations

import pytest

from epc_ros.timing.lockstep import LockstepGate, StepPairing, replay_times

DT = 1.0 / 1000.0


def test_gate_opens_once_every_required_input_answered():
    """The plant steps only after each required input answered; extra topics do not count."""
    gate = LockstepGate(("sl", "bl", "se", "be"))
    assert not gate.answer("sl") and not gate.answer("x_ref")
    assert not gate.answer("sl")  # a duplicate answers nothing new
    assert not gate.answer("bl") and not gate.answer("se")
    assert gate.missing() == ["be"]
    assert gate.answer("be")
    gate.open()
    assert gate.missing() == ["be", "bl", "se", "sl"]


def test_gate_needs_an_input():
    """Lockstep without any answering input is refused."""
    with pytest.raises(ValueError):
        LockstepGate(())


def test_pairing_by_count_whatever_the_interleaving():
    """The n-th message of each topic makes step n, in any arrival order, at t = n dt."""
    orders = [
        [("p_ch", 1.0), ("x_pst", 2.0), ("x_ref", 3.0), ("p_ch", 4.0), ("x_pst", 5.0), ("x_ref", 6.0)],
        [("x_ref", 3.0), ("x_ref", 6.0), ("x_pst", 2.0), ("p_ch", 1.0), ("x_pst", 5.0), ("p_ch", 4.0)],
    ]
    for order in orders:
        pairing = StepPairing(("p_ch", "x_pst", "x_ref"), DT)
        steps = [s for name, v in order for s in pairing.push(name, v)]
        assert steps == [(0.0, (1.0, 2.0, 3.0)), (1 * DT, (4.0, 5.0, 6.0))]


def test_pairing_with_a_lagging_topic_answers_in_order_once_it_arrives():
    """Set-points one step ahead wait; a lagging x_pst completes several steps at once."""
    pairing = StepPairing(("p_ch", "x_pst", "x_ref"), DT)
    for v in (10.0, 11.0, 12.0):
        assert list(pairing.push("x_ref", v)) == []
    for v in (0.0, 1.0):
        assert list(pairing.push("p_ch", v)) == []
    assert pairing.backlog("x_ref") == 3
    assert list(pairing.push("x_pst", 5.0)) == [(0.0, (0.0, 5.0, 10.0))]
    assert list(pairing.push("x_pst", 6.0)) == [(DT, (1.0, 6.0, 11.0))]
    assert pairing.n == 2 and pairing.backlog("x_ref") == 1


def test_pairing_time_base_is_k_dt():
    """Step times are n * dt as floats, as the offline closed loop's (bit for bit)."""
    pairing = StepPairing(("x_pst",), DT)
    times = [t for k in range(3001) for t, _ in pairing.push("x_pst", float(k))]
    assert times == [k * DT for k in range(3001)]


def test_replay_answers_duties_now_and_set_point_one_step_ahead():
    """Step 0 gets x_ref(t0) and x_ref(t1); step k gets x_ref(t_k+1); none past t_end."""
    assert replay_times(0, DT, 1.0) == (0.0, (0.0, DT))
    assert replay_times(5, DT, 1.0) == (5 * DT, (6 * DT,))
    assert replay_times(1000, DT, 1.0) == (1000 * DT, ())
