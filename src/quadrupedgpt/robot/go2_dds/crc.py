"""The CRC the Go2 checks on ``rt/lowcmd`` (and sets on ``rt/lowstate``), with no ``cyclonedds`` needed.

The robot computes it over the message as its C struct lies in memory (little-endian, 4-byte aligned:
``LowCmd_`` is 812 bytes, ``LowState_`` 1180), read as 32-bit little-endian words, all but the last
(the ``crc`` field itself). Each word is fed most significant bit first through a 32-bit CRC with the
polynomial 0x04C11DB7, register preset to 0xFFFFFFFF, no reflection and no final XOR. That is
CRC-32/MPEG-2 of the byte stream in which every word is written big-endian, so :func:`crc32_mpeg2` runs
it through zlib's (reflected) CRC-32 on bit-reversed bytes:

    mpeg2(x) = reflect32(zlib.crc32(reverse_bits_of_each_byte(x)) XOR 0xFFFFFFFF)

:func:`pack_lowcmd` / :func:`pack_lowstate` lay out any object with the messages' field names (a
:mod:`.messages` type, or a ``SimpleNamespace``) as those C structs.
"""

from __future__ import annotations

import struct
import zlib
from typing import Any

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_dds.sport_api import N_MOTORS

# C layouts: header, then the motors, then the rest ("x": padding the compiler inserts)
_HEADER = "4B4IH2x"                  # head[2], level_flag, frame_reserve, sn[2], version[2], bandwidth
_MOTOR_CMD = "B3x5f3I"               # mode, q, dq, tau, kp, kd, reserve[3]
_MOTOR_STATE = "B3x7fB3x3I"          # mode, q, dq, ddq, tau_est, q_raw, dq_raw, ddq_raw, temperature, lost, reserve[2]
LOWCMD_FORMAT = "<" + _HEADER + _MOTOR_CMD * N_MOTORS + "4B" + "55Bx" + "2I"
LOWSTATE_FORMAT = ("<" + _HEADER + "13fB3x" + _MOTOR_STATE * N_MOTORS + "4BiH4B15H"
                   + "8hI40BB3xfBB2x2f4H2I")
LOWCMD_SIZE = struct.calcsize(LOWCMD_FORMAT)        # 812
LOWSTATE_SIZE = struct.calcsize(LOWSTATE_FORMAT)    # 1180

_BIT_REVERSED = bytes(int(f"{i:08b}"[::-1], 2) for i in range(256))


def crc32_mpeg2(data: bytes) -> int:
    """CRC-32/MPEG-2 of ``data`` (poly 0x04C11DB7, init 0xFFFFFFFF, MSB first, no final XOR);
    its check value, for ``b"123456789"``, is 0x0376E6E7."""
    reflected = zlib.crc32(bytes(data).translate(_BIT_REVERSED)) ^ 0xFFFFFFFF
    return int(f"{reflected:032b}"[::-1], 2)


def crc32_words(packed: bytes) -> int:
    """The Go2's CRC of a packed message: its little-endian 32-bit words except the last, MSB first."""
    n = len(packed) // 4 - 1
    if len(packed) % 4 or n < 1:
        raise RobotError(f"a packed message is a whole number of 32-bit words, got {len(packed)} bytes")
    words = struct.unpack(f"<{n}I", packed[:4 * n])
    return crc32_mpeg2(struct.pack(f">{n}I", *words))


def _header(m: Any) -> list:
    return [*m.head, m.level_flag, m.frame_reserve, *m.sn, *m.version, m.bandwidth]


def pack_lowcmd(m: Any) -> bytes:
    """``LowCmd_`` (its field names) as the robot's 812-byte C struct."""
    values = _header(m)
    for c in m.motor_cmd:
        values += [c.mode, c.q, c.dq, c.tau, c.kp, c.kd, *c.reserve]
    values += [m.bms_cmd.off, *m.bms_cmd.reserve, *m.wireless_remote, *m.led, *m.fan, m.gpio, m.reserve, m.crc]
    return _pack(LOWCMD_FORMAT, values, "LowCmd_")


def pack_lowstate(m: Any) -> bytes:
    """``LowState_`` (its field names) as the robot's 1180-byte C struct."""
    imu, bms = m.imu_state, m.bms_state
    values = _header(m) + [*imu.quaternion, *imu.gyroscope, *imu.accelerometer, *imu.rpy, imu.temperature]
    for s in m.motor_state:
        values += [s.mode, s.q, s.dq, s.ddq, s.tau_est, s.q_raw, s.dq_raw, s.ddq_raw, s.temperature, s.lost,
                   *s.reserve]
    values += [bms.version_high, bms.version_low, bms.status, bms.soc, bms.current, bms.cycle, *bms.bq_ntc,
               *bms.mcu_ntc, *bms.cell_vol, *m.foot_force, *m.foot_force_est, m.tick, *m.wireless_remote,
               m.bit_flag, m.adc_reel, m.temperature_ntc1, m.temperature_ntc2, m.power_v, m.power_a,
               *m.fan_frequency, m.reserve, m.crc]
    return _pack(LOWSTATE_FORMAT, values, "LowState_")


def _pack(fmt: str, values: list, what: str) -> bytes:
    try:
        return struct.pack(fmt, *values)
    except struct.error as err:
        raise RobotError(f"{what} does not fit the robot's layout ({err}); "
                         f"{len(values)} values for {struct.calcsize(fmt)} bytes") from err


def lowcmd_crc(m: Any) -> int:
    """The CRC the robot expects in ``m.crc`` of a ``LowCmd_``."""
    return crc32_words(pack_lowcmd(m))


def lowstate_crc(m: Any) -> int:
    """The CRC the robot sets in ``m.crc`` of a ``LowState_``."""
    return crc32_words(pack_lowstate(m))
