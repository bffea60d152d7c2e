"""Lazy access to Unitree's ``unitree_sdk2py`` (the Go2's DDS sport-mode client), with install advice.

Nothing here imports the SDK at module import time. :func:`load_sdk` imports the four pieces the real
Go2 needs and raises :class:`~quadrupedgpt.errors.RobotError` with install instructions when the SDK is
missing or broken. Only the SDK's own import is caught: an error inside this project is not hidden.
"""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass
from typing import Any

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_dds.sport_api import SPORT_STATE_TOPIC

INSTALL_HELP = """\
Unitree's Python SDK (module unitree_sdk2py) is needed only for backend "unitree_sdk2py"; the default
backend "dds" speaks the robot's DDS interface without it (pip install -e ".[go2]").
Do not use the PyPI wheel `unitree-sdk2`: version 1.0.1 imports a package `b2` it does not ship, and its
pin cyclonedds==0.10.2 has no wheel for Python 3.11. The SDK's GitHub source runs on the cyclonedds 11
wheel (shown on loopback with cyclonedds 11.0.1); install it without its pin:

  pip install -e ".[go2]"                          # cyclonedds 11.0.1 (and pyrealsense2)
  git clone https://github.com/unitreerobotics/unitree_sdk2_python
  pip install --no-deps -e unitree_sdk2_python     # skips its cyclonedds==0.10.2 pin
  pip install numpy                                # its other requirement (opencv-python: its video client)

See docs/real_robot.md for the network setup and safety notes."""

@dataclass(frozen=True)
class UnitreeSDK:
    """The SDK pieces the real Go2 uses."""

    ChannelFactoryInitialize: Any
    ChannelSubscriber: Any
    SportClient: Any
    SportModeState_: Any


def sdk_available() -> bool:
    """True when a module named ``unitree_sdk2py`` can be found (it may still fail to import)."""
    return importlib.util.find_spec("unitree_sdk2py") is not None


def load_sdk() -> UnitreeSDK:
    """Import the SDK; RobotError with :data:`INSTALL_HELP` when it is missing or does not import."""
    if not sdk_available():
        raise RobotError("unitree_sdk2py is not installed.\n" + INSTALL_HELP)
    try:
        channel = importlib.import_module("unitree_sdk2py.core.channel")
        sport = importlib.import_module("unitree_sdk2py.go2.sport.sport_client")
        msgs = importlib.import_module("unitree_sdk2py.idl.unitree_go.msg.dds_")
    except ImportError as err:   # the broken PyPI wheel (no `b2`) or a missing cyclonedds land here
        raise RobotError(f"unitree_sdk2py is installed but does not import ({err}).\n" + INSTALL_HELP) from err
    return UnitreeSDK(channel.ChannelFactoryInitialize, channel.ChannelSubscriber, sport.SportClient,
                      msgs.SportModeState_)


def open_sdk_link(interface: str | None, domain_id: int = 0, timeout_s: float = 10.0):
    """Unitree's ``SportClient`` on ``interface`` and ``subscribe(on_state)``, which starts handing every
    ``SportModeState_`` to ``on_state`` (returns the subscriber; keep it)."""
    sdk = load_sdk()
    if interface:
        sdk.ChannelFactoryInitialize(domain_id, interface)
    else:
        sdk.ChannelFactoryInitialize(domain_id)
    client = sdk.SportClient()
    client.SetTimeout(timeout_s)
    client.Init()

    def subscribe(on_state):
        subscriber = sdk.ChannelSubscriber(SPORT_STATE_TOPIC, sdk.SportModeState_)
        subscriber.Init(on_state, 10)
        return subscriber

    return client, subscribe
