"""Step stamping (epc_ros.timing.stamps): scripted arrival orders, exact stamps."""

from __future__ import annotations

import pytest

from epc_ros.timing.stamps import StepStamper

P, X, S = "p_ch", "x_pst", "state"  # the plant's outputs, in its publishing order
OUT = (P, X, S)
SL, REF = "sl", "x_ref"  # inputs
MS = 1_000_000
T0 = 1_767_225_600 * 10**9  # /clock of step 0


def clock_of(k: int) -> int:
    return T0 + k * MS


def feed(st: StepStamper, script: list) -> list[tuple[str, int, object]]:
    """Run a script of ("clock", k) and (topic, payload[, receipt_ns]) entries; all output."""
    out = []
    for entry in script:
        if entry[0] == "clock":
            out += st.clock(clock_of(entry[1]))
        else:
            topic, payload, *receipt = entry
            out += st.message(topic, payload, receipt[0] if receipt else 0)
    return out


def step(k: int, *topics: str) -> list:
    """The messages of step k (payload ``"<topic><k>"``)."""
    return [(t, f"{t}{k}") for t in (topics or OUT)]


def test_clock_mode_in_order():
    """The outputs of step k and the inputs after them get the k-th clock stamp."""
    st = StepStamper(OUT, clock=True)
    out = feed(st, [("clock", 0), *step(0), (SL, "a"), ("clock", 1), *step(1), (REF, "b")])
    assert out == [(P, clock_of(0), "p_ch0"), (X, clock_of(0), "x_pst0"), (S, clock_of(0), "state0"),
                   (SL, clock_of(0), "a"), (P, clock_of(1), "p_ch1"), (X, clock_of(1), "x_pst1"),
                   (S, clock_of(1), "state1"), (REF, clock_of(1), "b")]
    assert st.pending == 0 and st.clocks == 2 and st.steps == 2


def test_late_clock_holds_messages_in_arrival_order():
    """Outputs taken before their step's /clock wait, with everything after them, until it comes."""
    st = StepStamper(OUT, clock=True)
    assert feed(st, [*step(0), (SL, "a"), *step(1, P)]) == []
    assert st.pending == 5
    assert st.clock(clock_of(0)) == [(P, clock_of(0), "p_ch0"), (X, clock_of(0), "x_pst0"),
                                     (S, clock_of(0), "state0"), (SL, clock_of(0), "a")]
    assert st.pending == 1
    assert st.clock(clock_of(1)) == [(P, clock_of(1), "p_ch1")]


def test_step_input_stamped_by_the_step_at_its_arrival():
    """An input between steps k and k+1 keeps step k's stamp however late the clocks come."""
    st = StepStamper(OUT, clock=True)
    out = feed(st, [*step(0), (SL, "answer0"), *step(1), ("clock", 0), ("clock", 1)])
    assert (SL, clock_of(0), "answer0") in out
    assert [o[0] for o in out] == [P, X, S, SL, P, X, S]


def test_lagging_output_topic_keeps_its_steps_stamp_clock():
    """x_pst three steps behind the other outputs gets the stamps of its own steps (clock mode)."""
    st = StepStamper(OUT, clock=True)
    script = []
    for k in range(6):
        script += [("clock", k), *step(k, P, S)]
        if k >= 3:
            script += step(k - 3, X)
    out = feed(st, script)
    assert [(t, s) for t, s, _ in out if t == X] == [(X, clock_of(k)) for k in range(3)]
    assert [(t, s) for t, s, _ in out if t == P] == [(P, clock_of(k)) for k in range(6)]


def test_lagging_output_topic_keeps_its_steps_stamp_receipt():
    """x_pst lagging behind gets the receipt stamp of its step's first output, not a new one."""
    st = StepStamper(OUT, clock=False)
    out = []
    for k in range(5):
        out += st.message(P, k, 100 * k)
        out += st.message(S, k, 100 * k + 10)
        if k >= 2:
            out += st.message(X, k - 2, 100 * k + 20)  # received two steps later
    assert [s for t, s, _ in out if t == X] == [0, 100, 200]
    assert [s for t, s, _ in out if t == S] == [0, 100, 200, 300, 400]


def test_receipt_mode_first_output_stamps_the_step():
    """Receipt mode: the outputs of a step share the receipt time of its first output."""
    st = StepStamper(OUT, clock=False)
    out = feed(st, [(P, 0, 1000), (X, 0, 1250), (S, 0, 1400), (SL, "a", 1500), (P, 1, 2000), (X, 1, 2001)])
    assert out == [(P, 1000, 0), (X, 1000, 0), (S, 1000, 0), (SL, 1000, "a"), (P, 2000, 1), (X, 2000, 1)]


def test_receipt_clock_standing_still_gives_strictly_increasing_stamps():
    """Steps received at the same (or an earlier) receipt time get stamps 1 ns apart."""
    st = StepStamper(OUT, clock=False)
    out = feed(st, [(P, 0, 5000), (X, 0, 5000), (P, 1, 5000), (X, 1, 5000), (P, 2, 4000), (P, 3, 5003)])
    assert [(t, s) for t, s, _ in out] == [(P, 5000), (X, 5000), (P, 5001), (X, 5001), (P, 5002), (P, 5003)]


def test_lost_message_shifts_that_topic_by_a_step():
    """A lost x_pst message makes that topic's later messages count one step late (others exact)."""
    st = StepStamper(OUT, clock=True)
    script = [("clock", 0), *step(0), ("clock", 1), *step(1, P, S), ("clock", 2), *step(2)]
    out = feed(st, script)
    assert [(s, v) for t, s, v in out if t == X] == [(clock_of(0), "x_pst0"), (clock_of(1), "x_pst2")]
    assert [s for t, s, _ in out if t == P] == [clock_of(0), clock_of(1), clock_of(2)]


def test_duplicate_message_runs_that_topic_a_step_ahead():
    """A duplicated p_ch counts as the next step's: it waits for that step's /clock."""
    st = StepStamper(OUT, clock=True)
    out = feed(st, [("clock", 0), (P, "p_ch0"), (P, "p_ch0"), (X, "x_pst0")])
    assert out == [(P, clock_of(0), "p_ch0")]
    assert st.pending == 2
    assert st.clock(clock_of(1)) == [(P, clock_of(1), "p_ch0"), (X, clock_of(0), "x_pst0")]


def test_inputs_before_the_first_step_clock_mode():
    """Clock mode: inputs before any output get step 0's clock stamp (waiting for it)."""
    st = StepStamper(OUT, clock=True)
    assert feed(st, [(SL, "a"), (REF, "b")]) == []
    assert st.clock(clock_of(0)) == [(SL, clock_of(0), "a"), (REF, clock_of(0), "b")]


def test_inputs_before_the_first_step_receipt_mode():
    """Receipt mode: inputs before any output get their receipt time; step 0 its own."""
    st = StepStamper(OUT, clock=False)
    out = feed(st, [(SL, "a", 700), (P, 0, 900), (SL, "b", 950)])
    assert out == [(SL, 700, "a"), (P, 900, 0), (SL, 900, "b")]


def test_count_mode_pairs_the_nth_input_with_step_n():
    """Count mode: the n-th message on an input topic gets step n's stamp, whatever the interleaving."""
    st = StepStamper(OUT, clock=True, inputs="count")
    out = feed(st, [("clock", 0), ("clock", 1), *step(0), *step(1), (SL, "a0"), (REF, "r0"), (SL, "a1"),
                    ("clock", 2), (REF, "r1"), (SL, "a2")])
    assert [(t, s, v) for t, s, v in out if t in (SL, REF)] == [
        (SL, clock_of(0), "a0"), (REF, clock_of(0), "r0"), (SL, clock_of(1), "a1"),
        (REF, clock_of(1), "r1"), (SL, clock_of(2), "a2")]


def test_count_mode_receipt_keeps_the_steps_stamp():
    """Count mode with receipt stamps: step n's answer gets step n's stamp after its outputs passed."""
    st = StepStamper(OUT, clock=False, inputs="count")
    out = feed(st, [(P, 0, 100), (X, 0, 110), (S, 0, 120), (SL, "a0", 130),
                    (P, 1, 200), (X, 1, 210), (S, 1, 220), (SL, "a1", 230)])
    assert [(s, v) for t, s, v in out if t == SL] == [(100, "a0"), (200, "a1")]


def test_receipt_inputs_keep_arrival_order_behind_waiting_outputs():
    """Receipt-stamped inputs get their receipt time but wait behind an output whose /clock is due."""
    st = StepStamper(OUT, clock=True, inputs="receipt")
    assert st.uses_receipt
    assert feed(st, [(P, "p_ch0"), (SL, "a", 42)]) == []
    assert st.clock(clock_of(0)) == [(P, clock_of(0), "p_ch0"), (SL, 42, "a")]


def test_flush_forces_waiting_messages():
    """flush() returns nothing unknown; flush(force_ns) stamps what still waits with force_ns."""
    st = StepStamper(OUT, clock=True)
    feed(st, [("clock", 0), *step(0), *step(1, P), (SL, "a")])
    assert st.flush() == []
    assert st.flush(force_ns=99) == [(P, 99, "p_ch1"), (SL, 99, "a")]
    assert st.pending == 0


def test_beyond_max_lag_gets_the_newest_stamp():
    """A topic more than max_lag steps behind gets the newest clock stamp (its own is forgotten)."""
    st = StepStamper(OUT, clock=True, max_lag=3)
    feed(st, [x for k in range(6) for x in [("clock", k), *step(k, P)]])
    assert st.message(X, "x_pst0", 0) == [(X, clock_of(5), "x_pst0")]  # step 0 < 5 - 3
    st2 = StepStamper(OUT, clock=False, max_lag=3)
    feed(st2, [(P, k, 100 * k) for k in range(6)])
    assert st2.message(X, 0, 50) == [(X, 501, 0)]  # a fresh stamp after the newest (500)


def test_receipt_mode_ignores_clock_stamps():
    """Receipt mode: clock stamps fed in change nothing."""
    st = StepStamper(OUT, clock=False)
    assert st.clock(clock_of(0)) == [] and st.clocks == 0
    assert st.message(P, 0, 7) == [(P, 7, 0)]


def test_uses_receipt():
    """receipt_ns is read only in receipt mode or for receipt-stamped inputs."""
    assert not StepStamper(OUT, clock=True).uses_receipt
    assert not StepStamper(OUT, clock=True, inputs="count").uses_receipt
    assert StepStamper(OUT, clock=False).uses_receipt


def test_bad_arguments():
    """An unknown input mode or a max_lag below 1 is refused."""
    with pytest.raises(ValueError, match="inputs="):
        StepStamper(OUT, clock=True, inputs="latest")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="max_lag"):
        StepStamper(OUT, clock=True, max_lag=0)


JS, CP = "joint_states", "chamber_pressure"  # stamped twins of x_pst and p_ch
TWINS = {X: JS, P: CP}


def test_dropout_keeps_every_sample_at_its_own_step_with_twins():
    """An x_pst dropout at step 1 (no x_pst, no joint_states): joint_states keeps its header
    stamps, x_pst its twin's, p_ch and state their clocks; nothing shifts."""
    st = StepStamper((*OUT, JS, CP), clock=True, twins=TWINS)
    out = []
    for k in range(4):
        out += st.clock(clock_of(k))
        for t in ((CP, P, S) if k == 1 else (CP, JS, P, X, S)):
            out += st.message(t, f"{t}{k}", 0, clock_of(k) if t in (JS, CP) else None)
    assert [(s, v) for t, s, v in out if t == X] == [(clock_of(k), f"x_pst{k}") for k in (0, 2, 3)]
    assert [(s, v) for t, s, v in out if t == JS] == [(clock_of(k), f"joint_states{k}") for k in (0, 2, 3)]
    assert [s for t, s, _ in out if t == S] == [clock_of(k) for k in range(4)]
    assert st.pending == 0


def test_twin_stamp_waits_for_the_twin_and_holds_arrival_order():
    """x_pst taken before its joint_states waits (with what came after it) for the twin's stamp."""
    st = StepStamper((*OUT, JS), clock=True, twins={X: JS})
    assert feed(st, [("clock", k) for k in range(3)]) == []
    assert st.message(JS, "js0", 0, clock_of(0)) == [(JS, clock_of(0), "js0")]
    assert st.message(X, "x0", 0) == [(X, clock_of(0), "x0")]
    assert st.message(X, "x2", 0) == [] and st.message(SL, "a", 0) == []  # step 1 dropped: x2 is step 2's
    assert st.message(JS, "js2", 0, clock_of(2)) == [(X, clock_of(2), "x2"), (SL, clock_of(1), "a"),
                                                     (JS, clock_of(2), "js2")]


def test_twin_that_never_sends_leaves_count_pairing():
    """A recorded twin with no message yet (a publisher of the Float64 topics only): count pairing."""
    st = StepStamper((*OUT, JS), clock=True, twins={X: JS})
    assert feed(st, [("clock", 0), (X, "x0"), ("clock", 1), (X, "x1")]) == [(X, clock_of(0), "x0"),
                                                                           (X, clock_of(1), "x1")]


def test_twin_waits_at_most_max_lag_steps():
    """A twin that stops sending: its partner falls back to the count stamp once max_lag behind."""
    st = StepStamper((*OUT, JS), clock=True, twins={X: JS}, max_lag=2)
    feed(st, [("clock", 0)])
    st.message(JS, "js0", 0, clock_of(0))
    assert st.message(X, "x0", 0) == [(X, clock_of(0), "x0")]
    assert st.message(X, "x1", 0) == []
    assert feed(st, [("clock", k) for k in range(1, 3)]) == []
    assert st.clock(clock_of(3)) == [(X, clock_of(1), "x1")]
    st.message(X, "x2", 0)
    assert st.flush(force_ns=99) == [(X, clock_of(2), "x2")]  # forced: the count stamp where known


def test_receipt_mode_ignores_keys():
    """Without a clock the plant's stamps are not the recorder's time base: count pairing."""
    st = StepStamper((*OUT, JS), clock=False, twins={X: JS})
    assert st.message(JS, "js0", 100, key=clock_of(5)) == [(JS, 100, "js0")]
    assert st.message(X, "x0", 120) == [(X, 100, "x0")]


def test_events_take_the_latest_step_under_count_inputs():
    """Fault events are no lockstep answers: the latest step's stamp, whatever ``inputs`` says."""
    st = StepStamper(OUT, clock=True, inputs="count", events=("fault_events",))
    out = feed(st, [("clock", 0), ("clock", 1), *step(0), *step(1), ("fault_events", "e"), (SL, "a0")])
    assert ("fault_events", clock_of(1), "e") in out and (SL, clock_of(0), "a0") in out
