"""Which robot state messages to trust, and how well the stream keeps up: order, lateness, rate, age.

Every ``rt/sportmodestate`` carries the sender's ``stamp`` (s). The robot's clock and this computer's
are not the same clock, so a message's age cannot be read directly. :class:`StateMonitor` keeps the
smallest ``arrival − stamp`` seen so far as the link's baseline (the fastest delivery, clock offset
included); a message's *age* is how much later than that it arrived. Then:

* a stamp that is not newer than the last accepted one is *out of order* (or repeated): ignored;
* an age above ``max_age_s`` is *late*: ignored.

An ignored message does not refresh the state, so a stream of late messages trips the watchdog like no
message at all. A zero stamp (a sender that does not fill it) is accepted without either check and
counted as ``unstamped``. A sender whose clock steps backwards is seen as out of order until it passes
its last stamp again; a forward step only lowers the baseline.

Rate and age (:meth:`StateMonitor.stats`): the rate of accepted (*fresh*) and of all received
messages over the last ``rate_window_s`` (local arrival times), the mean fresh rate since the first
message, and the percentiles of the age of the last ``age_samples`` in-order stamped messages, late
ones included (each age relative to the baseline when it arrived). :meth:`StateMonitor.low_rate_s`
says for how long the fresh rate has stayed below a threshold, as sampled by its caller (the watchdog).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

OUT_OF_ORDER, LATE = "out of order", "late"


@dataclass
class StateMonitor:
    """Order, lateness, rate and age of one state stream (not thread-safe: the caller holds a lock)."""

    max_age_s: float
    rate_window_s: float = 0.25
    age_samples: int = 2000
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ("received", "accepted", "out_of_order", "late", "unstamped"), 0))
    _last_stamp_s: float = -math.inf
    _baseline_s: float = math.inf
    _first_s: float | None = None
    _low_since_s: float | None = None

    def __post_init__(self) -> None:
        self._received: deque[float] = deque()      # arrival times within the rate window
        self._accepted: deque[float] = deque()
        self._ages: deque[float] = deque(maxlen=self.age_samples)

    def check(self, stamp_s: float, received_s: float) -> str | None:
        """None to accept the message stamped ``stamp_s`` that arrived at ``received_s`` (local clock);
        otherwise why it is ignored (:data:`OUT_OF_ORDER`, :data:`LATE`)."""
        self.counts["received"] += 1
        self._received.append(received_s)
        if self._first_s is None:
            self._first_s = received_s
        why = self._judge(stamp_s, received_s)
        if why is None:
            self.counts["accepted"] += 1
            self._accepted.append(received_s)
        self._trim(received_s)
        return why

    def _judge(self, stamp_s: float, received_s: float) -> str | None:
        if stamp_s == 0.0:
            self.counts["unstamped"] += 1
            return None
        if stamp_s <= self._last_stamp_s:
            self.counts["out_of_order"] += 1
            return OUT_OF_ORDER
        offset = received_s - stamp_s
        self._baseline_s = min(self._baseline_s, offset)
        self._ages.append(offset - self._baseline_s)
        if offset - self._baseline_s > self.max_age_s:
            self.counts["late"] += 1
            return LATE
        self._last_stamp_s = stamp_s
        return None

    def _trim(self, now_s: float) -> None:
        for times in (self._received, self._accepted):
            while times and times[0] <= now_s - self.rate_window_s:
                times.popleft()

    def rate_hz(self, now_s: float, fresh: bool = True) -> float | None:
        """Messages per second (accepted ones, or with ``fresh=False`` all received) over the last
        ``rate_window_s`` before ``now_s``; None until the stream has been watched that long."""
        if self._first_s is None or now_s - self._first_s < self.rate_window_s:
            return None
        self._trim(now_s)
        return len(self._accepted if fresh else self._received) / self.rate_window_s

    def low_rate_s(self, now_s: float, min_hz: float) -> float:
        """How long (s) the fresh rate has been below ``min_hz``, counted from the first call that saw
        it below; 0.0 while it is not (or ``min_hz <= 0``: the check is off)."""
        hz = self.rate_hz(now_s)
        if min_hz <= 0.0 or hz is None or hz >= min_hz:
            self._low_since_s = None
            return 0.0
        if self._low_since_s is None:
            self._low_since_s = now_s
        return now_s - self._low_since_s

    def reset_low_rate(self) -> None:
        self._low_since_s = None

    def stats(self, now_s: float) -> dict[str, float | int | None]:
        """Counts, rates (Hz, None before one window) and age percentiles (ms, None before any stamped
        message) as one flat dict."""
        ages_ms = 1000.0 * np.asarray(self._ages, float)
        p50, p95, p99 = np.percentile(ages_ms, [50, 95, 99]) if ages_ms.size else (None, None, None)

        def ms(v: float | None) -> float | None:
            return None if v is None else round(float(v), 3)

        fresh, received = self.rate_hz(now_s), self.rate_hz(now_s, fresh=False)
        watched_s = None if self._first_s is None else now_s - self._first_s
        return {**self.counts,
                "state_hz": None if fresh is None else round(fresh, 1),
                "received_hz": None if received is None else round(received, 1),
                "mean_state_hz": round(self.counts["accepted"] / watched_s, 1) if watched_s else None,
                "rate_window_s": self.rate_window_s,
                "age_p50_ms": ms(p50), "age_p95_ms": ms(p95), "age_p99_ms": ms(p99),
                "age_max_ms": ms(ages_ms.max()) if ages_ms.size else None, "age_samples": int(ages_ms.size)}

    def ignored(self) -> str:
        """The ignored messages in words, for a fault message."""
        return f"{self.counts['late']} late and {self.counts['out_of_order']} out-of-order messages ignored"


def stamp_seconds(msg: object) -> float:
    """A ``SportModeState_``'s ``stamp`` in seconds (0.0 when it has none)."""
    stamp = getattr(msg, "stamp", None)
    if stamp is None:
        return 0.0
    return float(getattr(stamp, "sec", 0)) + 1e-9 * float(getattr(stamp, "nanosec", 0))
