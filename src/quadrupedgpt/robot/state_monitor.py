"""Which robot state messages to trust: order and lateness by the sender's stamp.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

OUT_OF_ORDER, LATE = "out of order", "late"


@dataclass
class StateMonitor:
    """Order and lateness checks of one state stream (not thread-safe: the caller holds a lock)."""

    max_age_s: float
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ("received", "accepted", "out_of_order", "late", "unstamped"), 0))
    _last_stamp_s: float = -math.inf
    _baseline_s: float = math.inf

    def check(self, stamp_s: float, received_s: float) -> str | None:
        """None to accept the message stamped ``stamp_s`` that arrived at ``received_s`` (local clock);
        otherwise why it is ignored (:data:`OUT_OF_ORDER`, :data:`LATE`)."""
        self.counts["received"] += 1
        if stamp_s == 0.0:
            self.counts["unstamped"] += 1
            self.counts["accepted"] += 1
            return None
        if stamp_s <= self._last_stamp_s:
            self.counts["out_of_order"] += 1
            return OUT_OF_ORDER
        offset = received_s - stamp_s
        self._baseline_s = min(self._baseline_s, offset)
        if offset - self._baseline_s > self.max_age_s:
            self.counts["late"] += 1
            return LATE
        self._last_stamp_s = stamp_s
        self.counts["accepted"] += 1
        return None

    def ignored(self) -> str:
        """The ignored messages in words, for a fault message."""
        return f"{self.counts['late']} late and {self.counts['out_of_order']} out-of-order messages ignored"


def stamp_seconds(msg: object) -> float:
    """A ``SportModeState_``'s ``stamp`` in seconds (0.0 when it has none)."""
    stamp = getattr(msg, "stamp", None)
    if stamp is None:
        return 0.0
    return float(getattr(stamp, "sec", 0)) + 1e-9 * float(getattr(stamp, "nanosec", 0))
