"""A CycloneDDS participant on one network interface, with the readers and writers the Go2's topics need.

The interface is chosen with a CycloneDDS configuration passed as a string (nothing is written to disk):
``lo`` for loopback (the simulated Go2 on this computer), the Ethernet port wired to a robot otherwise,
or None to let CycloneDDS pick. QoS are CycloneDDS's defaults, as ``unitree_sdk2py`` uses them.

CycloneDDS holds one configuration per domain and process: a second :class:`DDSNode` in the same process
shares the first one's domain and must ask for the same interface.
"""

from __future__ import annotations

import importlib
import importlib.util
import socket
import threading
import time
from collections.abc import Callable
from typing import Any

from quadrupedgpt.errors import RobotError

INSTALL_HELP = ('the Go2\'s DDS interface needs the CycloneDDS Python binding (cyclonedds 11.0.1 has wheels '
                'for Python 3.11): pip install -e ".[go2]"')

_CONFIG = ('<?xml version="1.0" encoding="UTF-8"?><CycloneDDS><Domain Id="any"><General><Interfaces>'
           '{interface}</Interfaces></General></Domain></CycloneDDS>')
_DOMAINS: dict[int, tuple[Any, str | None]] = {}
_LOCK = threading.Lock()


def cyclonedds_available() -> bool:
    return importlib.util.find_spec("cyclonedds") is not None


def require_cyclonedds() -> None:
    """RobotError with the install command when the ``cyclonedds`` binding is missing."""
    if not cyclonedds_available():
        raise RobotError("cyclonedds is not installed: " + INSTALL_HELP)


def dds_config(interface: str | None) -> str:
    """The CycloneDDS configuration XML that binds a domain to ``interface`` (None: CycloneDDS chooses)."""
    if interface is None:
        nic = '<NetworkInterface autodetermine="true" priority="default" multicast="default"/>'
    else:
        if not interface.replace("-", "").replace("_", "").replace(".", "").isalnum():
            raise RobotError(f"network interface name {interface!r} is not a plain interface name (e.g. lo, eth0)")
        nic = f'<NetworkInterface name="{interface}" priority="default" multicast="default"/>'
    return _CONFIG.format(interface=nic)


def _interfaces() -> str:
    try:
        return ", ".join(name for _, name in socket.if_nameindex())
    except OSError:
        return "?"


class DDSNode:
    """One DomainParticipant on ``interface`` in ``domain_id``; makes topics, writers and readers."""

    def __init__(self, interface: str | None = "lo", domain_id: int = 0):
        require_cyclonedds()
        from cyclonedds.core import DDSException
        from cyclonedds.domain import Domain, DomainParticipant

        self.interface, self.domain_id = interface, domain_id
        with _LOCK:
            held = _DOMAINS.get(domain_id)
            if held is not None and held[1] != interface:
                raise RobotError(f"DDS domain {domain_id} is already open on interface {held[1]!r} in this process; "
                                 f"cannot open it on {interface!r} too")
            try:
                if held is None:
                    _DOMAINS[domain_id] = (Domain(domain_id, dds_config(interface)), interface)
                self.participant = DomainParticipant(domain_id)
            except DDSException as err:
                _DOMAINS.pop(domain_id, None)
                raise RobotError(f"could not open DDS domain {domain_id} on interface {interface!r} ({err}); "
                                 f"interfaces here: {_interfaces()}") from err
        self._topics: dict[str, Any] = {}

    def topic(self, name: str, msg_type: type) -> Any:
        from cyclonedds.topic import Topic

        if name not in self._topics:
            self._topics[name] = Topic(self.participant, name, msg_type)
        return self._topics[name]

    def writer(self, name: str, msg_type: type) -> Any:
        from cyclonedds.pub import DataWriter

        return DataWriter(self.participant, self.topic(name, msg_type))

    def reader(self, name: str, msg_type: type, on_sample: Callable[[Any], None] | None = None,
               depth: int = 1) -> Any:
        """A reader of ``name`` that keeps the newest ``depth`` samples until they are taken; with
        ``on_sample`` every valid sample is handed to it on CycloneDDS's listener thread, otherwise
        :func:`take_valid` polls it."""
        from cyclonedds.core import Listener, Policy, Qos
        from cyclonedds.sub import DataReader

        qos = Qos(Policy.History.KeepLast(depth))
        if on_sample is None:
            return DataReader(self.participant, self.topic(name, msg_type), qos=qos)

        def on_data_available(reader: Any) -> None:
            for sample in take_valid(reader):
                on_sample(sample)

        return DataReader(self.participant, self.topic(name, msg_type), qos=qos,
                          listener=Listener(on_data_available=on_data_available))


def take_valid(reader: Any, n: int = 64) -> list[Any]:
    """The samples waiting in ``reader`` (up to ``n``), without the invalid ones (disposals)."""
    from cyclonedds.internal import InvalidSample

    return [s for s in reader.take(N=n) if not isinstance(s, InvalidSample)]


def wait_matched(writer: Any, timeout_s: float, sleep: Callable[[float], None] = time.sleep) -> bool:
    """Wait until ``writer`` has found a reader (discovery takes tens of ms); False on timeout."""
    end = time.monotonic() + timeout_s
    while writer.get_publication_matched_status().current_count == 0:
        if time.monotonic() > end:
            return False
        sleep(0.01)
    return True
