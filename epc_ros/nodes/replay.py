"""``epc_replay``: plays a bag, a duty schedule CSV (``t,sl,bl,se,be``, zero-order hold) or a
set-point profile CSV (``t,x_ref``, linear between knots: epc_ros.control.profiles) into the
graph (the ``ros2 bag play`` this environment lacks).

Timed mode (default): each message at its recorded time after the start (steady wall
clock, divided by ``rate``; by default without messages that only repeat their topic's
previous value, which changes nothing for zero-order-held inputs); optionally publishing
``/clock`` from the recording's time base, so a plant with ``use_sim_time`` follows it.
Lockstep mode (``lockstep:=true``, for a plant in ``clock_mode:=sim`` + ``lockstep``): no
timing of its own; on the plant's step k (its k-th ``/epc/x_pst``, ``t_k = k / rate_hz``) it answers with all four duty
cycles in force at ``t_k`` and, one step ahead, the set-point ``x_ref(t_{k+1})`` (at step 0
also ``x_ref(t_0)``), so that the n-th set-point message belongs to step n (:mod:`epc_ros.timing.lockstep`).

Set-point preview (``preview:=T`` > 0, for a controller with ``t_preview:=T``): with every x_ref
message ``x_ref(t)`` also ``epc/x_ref_preview`` = ``x_ref(t + T)`` (the recording's last value past its
end), published with it (lockstep: just before it); what a planner that knows its trajectory ahead would publish.
"""

from __future__ import annotations

import csv
import time
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.subscription import Subscription
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64

from .. import topics
from ..control.params import T_PREVIEW_MAX
from ..control.profiles import ProfileError, XRefProfile
from ..io.bag_meta import BagError
from ..io.bag_read import read_bag
from ..io.formats import resolve
from ..io.table import read_text
from ..io.trace_bag import first_duty_ns
from ..models.parameters import ParameterError
from ..schema import setting, validate_settings
from ..simulation import DutySchedule
from ..timing.lockstep import replay_times
from ._startwait import START_TIMEOUT_STATUS, StartWait, missing_readers, node_names
from .base import StoppableNode
from .config import MAX_RATE_HZ, RealtimeConfig
from .process import run
from .qos import LATEST

INPUTS: tuple[str, ...] = (*topics.DUTY.values(), topics.X_REF)
"""Topics a replay publishes by default: the inputs of the plant and of the controller."""


@dataclass(frozen=True)
class Series:
    """Zero-order-held values of one topic at times ``t`` [s] from the recording's start."""

    t: np.ndarray
    values: np.ndarray
    _t: list[float] = field(init=False, repr=False, compare=False)  # the same as Python floats:
    _values: list[float] = field(init=False, repr=False, compare=False)  # a lookup per step costs 0.3 us, not 3

    def __post_init__(self) -> None:
        object.__setattr__(self, "_t", self.t.tolist())
        object.__setattr__(self, "_values", [float(v) for v in self.values.tolist()])

    def at(self, t: float) -> float | None:
        """Value in force at ``t`` (None before the first sample)."""
        k = bisect_right(self._t, t + 1e-12) - 1
        return None if k < 0 else self._values[k]


def load_recording(path: str | Path, only: tuple[str, ...] = INPUTS,
                   dt: float = 1e-3) -> tuple[dict[str, Series], int]:
    """Series by topic of a bag (time 0 at its first duty message, or first message) or of
    a duty / set-point CSV (a ``t,x_ref`` profile is linear between knots: sampled every
    ``dt`` [s]); with the recording's start time [ns] (0 for CSV files)."""
    kind, path = resolve(path)
    if kind == "bag":
        bag = read_bag(path, only=only)
        scalar = [t for t in only if t in bag.times and bag.values[t].ndim == 1]
        if not scalar:
            raise BagError(f"{path}: none of {', '.join(only)} in the bag")
        try:
            t0 = first_duty_ns(bag)
        except BagError:
            t0 = int(min(bag.times[t][0] for t in scalar))
        return {t: Series((bag.times[t] - t0) * 1e-9, bag.values[t]) for t in scalar}, t0
    header = next(csv.reader([read_text(path).partition("\n")[0]]), [])
    if "x_ref" in [h.strip() for h in header]:
        try:
            profile = XRefProfile.from_csv(path)
        except ProfileError as exc:
            raise ParameterError(str(exc)) from None
        t = np.arange(round(profile.t_end / dt) + 1) * dt
        return {topics.X_REF: Series(t, np.asarray(profile(t)))}, 0
    sched = DutySchedule.from_csv(path)
    return {topics.DUTY[v]: Series(sched.t, sched.duty[:, j]) for j, v in enumerate(topics.DUTY)}, 0


@dataclass(frozen=True)
class ReplayConfig:
    """Parameters of the replay node (read-only)."""

    file: str = setting("", "bag directory, t,sl,bl,se,be CSV or t,x_ref CSV (required)")
    topics: tuple[str, ...] = setting(tuple(topics.local(t) for t in INPUTS),
                                      "topics to play (those present; relative names: in the node's namespace)",
                                      choices=(*(topics.local(t) for t in INPUTS), *INPUTS))
    rate: float = setting(1.0, "playback speed factor", lo=1e-3, hi=1e3)
    publish_clock: bool = setting(False, "publish /clock from the recording's time")
    clock_hz: float = setting(1000.0, "/clock publication rate (wall)", unit="Hz", lo=1.0, hi=MAX_RATE_HZ)
    lockstep: bool = setting(False, "answer each plant step instead of timing")
    rate_hz: float = setting(1000.0, "lockstep: the plant's step rate; sampling rate of x_ref profiles",
                             unit="Hz", lo=1.0, hi=MAX_RATE_HZ)
    wait_for_subscribers: int = setting(1, "timed mode: start once every played topic (and /clock) has this many "
                                        "subscribers (epc/x_ref_preview: one)", lo=0, hi=1000)
    start_delay: float = setting(1.5, "wall time from matched to start: lets the readers match too (DDS matches "
                                 "the writer side first)", unit="s", lo=0.0, hi=3600.0)
    wait_for_plant: bool = setting(False, "timed mode: also wait for the plant to step (a first epc/x_pst)")
    start_timeout: float = setting(60.0, "timed mode: most wall time to wait for the readers "
                                   "(wait_for_subscribers) and the plant (wait_for_plant); then one error line naming "
                                   "what is missing and exit status 3", unit="s", lo=0.1, hi=86400.0)
    t_end: float = setting(0.0, "stop at this recording time (0: its end)", unit="s", lo=0.0, hi=1e9)
    skip_repeats: bool = setting(True, "timed mode: leave out a message repeating its topic's previous value "
                                 "(x_ref and its preview: only within setpoint_period)")
    setpoint_period: float = setting(0.01, "timed mode: x_ref (and its preview) again after this long when unchanged, "
                                     "as a transmission controller keeps sending it (the controller's set-point "
                                     "timeout watches the stream; 0: changes only)", unit="s", lo=0.0, hi=3600.0)
    exit_at_end: bool = setting(True, "stop the node after the last message")
    preview: float = setting(0.0, "with each x_ref(t) also publish epc/x_ref_preview = x_ref(t + preview)"
                             " (0: not)", unit="s", lo=0.0, hi=T_PREVIEW_MAX)

    def __post_init__(self) -> None:
        validate_settings(self)
        if not self.file:
            raise ParameterError("file: a bag directory or CSV file to play is required")
        if not Path(self.file).exists():
            raise ParameterError(f"file={self.file!r}: no such file or directory")


class ReplayNode(StoppableNode):
    """Publishes a recording's input topics at their recorded timing or in lockstep."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_replay", **kwargs)
        self.config = cfg = self.declare_config(ReplayConfig)
        self.realtime = self.declare_config(RealtimeConfig)
        path = cfg.file
        played = {topics.canonical(name): name for name in cfg.topics}  # recording's name: name published
        try:
            self.series, self.t0_ns = load_recording(path, tuple(played), 1.0 / cfg.rate_hz)
        except (ValueError, OSError, csv.Error) as exc:  # BagError, ScheduleError, bytes that are not text
            raise ParameterError(f"file={path!r}: {exc}") from None
        self.rate = cfg.rate
        self.lockstep = cfg.lockstep
        self.dt = 1.0 / cfg.rate_hz
        self.t_end = cfg.t_end or max(float(s.t[-1]) for s in self.series.values())
        self.pubs = {t: self.epc_publisher(Float64, played[t]) for t in self.series}
        self.n_published = dict.fromkeys(self.series, 0)
        self._events = sorted(
            (t, topic, value) for topic, s in self.series.items()
            for t, value in self._kept(topic, s.t, s.values))
        self.preview = cfg.preview if topics.X_REF in self.series else 0.0
        if self.preview > 0.0:
            self.pubs[topics.X_REF_PREVIEW] = self.epc_publisher(Float64, topics.local(topics.X_REF_PREVIEW))
            self.n_published[topics.X_REF_PREVIEW] = 0
            self._events = sorted(self._events + self._preview_events())
        self._next = 0
        self._k = 0
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._wall0: float | None = None
        self._ready_at: float | None = None
        self.pub_clock = self.epc_publisher(ClockMsg, topics.CLOCK) if cfg.publish_clock else None
        self._plant_sub: Subscription | None = None  # timed mode with wait_for_plant: until the start
        if self.lockstep:
            self.epc_subscription(Float64, topics.X_PST, self._on_step)
        else:
            self._start_wait = StartWait(self, cfg.start_timeout)
            self._plant_stepping = not cfg.wait_for_plant
            if cfg.wait_for_plant:
                self._plant_sub = self.epc_subscription(Float64, topics.X_PST, self._on_plant_step, LATEST)
            self.create_timer(min(1e-3, 1.0 / cfg.clock_hz), self._tick, clock=self._steady)
        self.get_logger().info(
            f"{path}: {len(self._events)} messages on {', '.join(self.series)} over {self.t_end:g} s"
            f"{' (lockstep)' if self.lockstep else f' at rate {self.rate:g}'}")

    def realtime_request(self) -> RealtimeConfig | None:
        """Timed playback is a real-time source (a transmission controller's set-point stream):
        SCHED_FIFO as the plant and the controller; none in lockstep."""
        return None if self.lockstep else self.realtime

    def _kept(self, topic: str, t: np.ndarray, values: np.ndarray) -> list[tuple[float, float]]:
        """Timed mode: the (t, value) of ``topic`` played up to t_end; with ``skip_repeats`` a value
        repeating the previous one is left out, for a set-point only within ``setpoint_period``."""
        cfg = self.config
        keepalive = cfg.setpoint_period if topic in (topics.X_REF, topics.X_REF_PREVIEW) else 0.0
        out: list[tuple[float, float]] = []
        last_t = -np.inf
        for i in range(t.size):
            ti, value = float(t[i]), float(values[i])
            if ti > self.t_end + 1e-12:
                break
            repeat = i > 0 and value == values[i - 1]
            if not (cfg.skip_repeats and repeat and (keepalive <= 0.0 or ti - last_t < keepalive - 1e-9)):
                out.append((ti, value))
                last_t = ti
        return out

    def _preview_events(self) -> list[tuple[float, str, float]]:
        """Timed mode: ``(t, X_REF_PREVIEW, x_ref(t + preview))`` at the x_ref sample times, kept as
        :meth:`_kept` keeps them."""
        s = self.series[topics.X_REF]
        ahead = [s.at(float(t) + self.preview) for t in s.t]
        values = np.array([float(s.values[-1] if v is None else v) for v in ahead])
        return [(t, topics.X_REF_PREVIEW, v) for t, v in self._kept(topics.X_REF_PREVIEW, s.t, values)]

    def _publish(self, topic: str, value: float) -> None:
        self.pubs[topic].publish(Float64(data=value))
        self.n_published[topic] += 1

    def _on_step(self, _msg: Float64) -> None:
        """Lockstep: answer plant step k with the duties at t_k and x_ref(t_k+1) (epc_ros.timing.lockstep)."""
        t_k, t_refs = replay_times(self._k, self.dt, self.t_end)
        if t_k > self.t_end + 1e-12:
            self.done = self.config.exit_at_end
            return
        for topic, s in self.series.items():
            duty = topic in topics.DUTY.values()
            before_start = 0.0 if duty else float(s.values[0])  # valves closed; the first set-point
            for t in ((t_k,) if duty else t_refs):
                if not duty and self.preview > 0.0:
                    ahead = s.at(t + self.preview)
                    self._publish(topics.X_REF_PREVIEW, before_start if ahead is None else ahead)
                value = s.at(t)
                self._publish(topic, before_start if value is None else value)
        self._k += 1
        if t_k >= self.t_end - 1e-12:  # the last step answered
            self.done = self.config.exit_at_end

    def _on_plant_step(self, _msg: Float64) -> None:
        self._plant_stepping = True

    def start_missing(self) -> list[str]:
        """Timed mode: the played topics (and /clock) with fewer readers than ``wait_for_subscribers``
        (epc/x_ref_preview: one, the controller), named with the readers seen; with ``wait_for_plant``
        the plant until its first x_pst; empty once all is there."""
        n = self.config.wait_for_subscribers
        outputs = [(pub, min(n, 1) if topic == topics.X_REF_PREVIEW else n) for topic, pub in self.pubs.items()]
        if self.pub_clock is not None:
            outputs.append((self.pub_clock, n))
        missing = missing_readers(self, outputs)
        if self._plant_sub is not None and not self._plant_stepping:
            writers = ", ".join(node_names(self.get_publishers_info_by_topic(self._plant_sub.topic_name))) or "none"
            missing.append(f"{self._plant_sub.topic_name}: no message yet (the plant is not stepping; "
                           f"publishers on the graph: {writers})")
        return missing

    def _tick(self) -> None:
        """Timed mode: publish everything due by now (wall time x rate), once every played topic
        has its readers (logged, at most ``start_timeout``: then exit status 3) and ``start_delay`` passed."""
        if self.done:
            return
        now = time.monotonic()
        if self._wall0 is None:
            if missing := self.start_missing():
                self._ready_at = None
                if self._start_wait.waiting(missing, now):
                    self.exit_status = START_TIMEOUT_STATUS
                    self.done = True
                return
            if self._ready_at is None:
                self._ready_at = now
                self._start_wait.met(f"every played topic has {self.config.wait_for_subscribers} readers"
                                     f"{', the plant steps' if self._plant_sub is not None else ''}; "
                                     f"first message in {self.config.start_delay:g} s", now)
            if now - self._ready_at < self.config.start_delay:
                return
            self._wall0 = now
            if self._plant_sub is not None:  # its 1 kHz callbacks are of no use from now on
                self.destroy_subscription(self._plant_sub)
                self._plant_sub = None
        t = (now - self._wall0) * self.rate
        if self.pub_clock is not None:
            msg = ClockMsg()
            msg.clock.sec, msg.clock.nanosec = divmod(self.t0_ns + round(min(t, self.t_end) * 1e9), 10**9)
            self.pub_clock.publish(msg)
        while self._next < len(self._events) and self._events[self._next][0] <= t:
            _, topic, value = self._events[self._next]
            self._publish(topic, value)
            self._next += 1
        if t > self.t_end and self._next >= len(self._events):
            self.done = self.config.exit_at_end


def main(args: list[str] | None = None) -> None:
    """Entry point of ``epc-replay`` / ``ros2 run epc_ros replay``."""
    raise SystemExit(run(ReplayNode, args))


if __name__ == "__main__":
    main()
