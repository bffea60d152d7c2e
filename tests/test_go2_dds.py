"""The Go2's DDS types and the LowCmd CRC, checked against values Unitree's own code computes."""

from __future__ import annotations

import random
import struct
from types import SimpleNamespace

import pytest

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.go2_dds import crc
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.transport import cyclonedds_available, dds_config

needs_dds = pytest.mark.skipif(not cyclonedds_available(), reason="cyclonedds (the [go2] extra) is not installed")


def unitree_crc_reference(words: list[int]) -> int:
    """The robot's CRC as its firmware describes it: per 32-bit word, MSB first, shift the register and
    XOR the polynomial when the bit shifted out was set; then XOR the polynomial when the data bit is."""
    reg, poly = 0xFFFFFFFF, 0x04C11DB7
    for word in words:
        for b in range(31, -1, -1):
            top = reg & 0x80000000
            reg = (reg << 1) & 0xFFFFFFFF
            if top:
                reg ^= poly
            if (word >> b) & 1:
                reg ^= poly
    return reg


def test_crc32_mpeg2_check_value_and_the_word_reference():
    assert crc.crc32_mpeg2(b"123456789") == 0x0376E6E7        # the catalogued CRC-32/MPEG-2 check
    rng = random.Random(0)
    for n in (2, 5, 33):
        words = [rng.getrandbits(32) for _ in range(n)]
        packed = struct.pack(f"<{n}I", *words)
        assert crc.crc32_words(packed) == unitree_crc_reference(words[:-1])
    with pytest.raises(RobotError, match="32-bit words"):
        crc.crc32_words(b"abcdef")


def motor_cmds(**first: float) -> list[SimpleNamespace]:
    zero = {"mode": 0, "q": 0.0, "dq": 0.0, "tau": 0.0, "kp": 0.0, "kd": 0.0, "reserve": [0, 0, 0]}
    return [SimpleNamespace(**{**zero, **(first if i == 0 else {})}) for i in range(api.N_MOTORS)]


def lowcmd(**first: float) -> SimpleNamespace:
    return SimpleNamespace(head=[0, 0], level_flag=0, frame_reserve=0, sn=[0, 0], version=[0, 0], bandwidth=0,
                           motor_cmd=motor_cmds(**first), bms_cmd=SimpleNamespace(off=0, reserve=[0, 0, 0]),
                           wireless_remote=[0] * 40, led=[0] * 12, fan=[0, 0], gpio=0, reserve=0, crc=0)


def test_lowcmd_crc_matches_unitree_sdk_values():
    # values computed by unitree_sdk2py (utils/crc.py with its crc_amd64.so) for these two messages
    assert crc.LOWCMD_SIZE == 812 and crc.LOWSTATE_SIZE == 1180
    assert crc.lowcmd_crc(lowcmd()) == 0x4B5A4880
    msg = lowcmd(mode=1, q=0.5, kp=20.0, kd=0.5)
    msg.head, msg.level_flag = [0xFE, 0xEF], 0xFF
    assert crc.lowcmd_crc(msg) == 0x697E181C
    msg.crc = 0x697E181C                          # the crc field itself is not covered
    assert crc.lowcmd_crc(msg) == 0x697E181C
    msg.motor_cmd[0].q = 0.5001                   # one changed float changes it
    assert crc.lowcmd_crc(msg) != 0x697E181C
    msg.gpio = 300
    with pytest.raises(RobotError, match="LowCmd_ does not fit"):
        crc.lowcmd_crc(msg)


def test_dds_config_names_the_interface_and_refuses_odd_names():
    assert '<NetworkInterface name="lo"' in dds_config("lo")
    assert "autodetermine" in dds_config(None)
    with pytest.raises(RobotError, match="not a plain interface name"):
        dds_config('lo"/><x')


def test_api_ids_are_the_robots():
    assert api.SPORT_API_IDS["Move"] == 1008 and api.SPORT_API_IDS["StandDown"] == 1005
    assert api.SPORT_API_IDS["Hello"] == 1016 and api.SPORT_API_NAMES[1001] == "Damp"
    assert api.SPORT_REQUEST_TOPIC == "rt/api/sport/request"


@needs_dds
def test_message_types_carry_the_robots_type_names_and_layout():
    from quadrupedgpt.robot.go2_dds import messages as M

    assert M.LowCmd_.__idl_typename__ == "unitree_go.msg.dds_.LowCmd_"
    assert M.Request_.__idl_typename__ == "unitree_api.msg.dds_.Request_"
    state, cmd = M.LowState_(), M.LowCmd_()
    assert len(state.motor_state) == len(cmd.motor_cmd) == 20 and len(M.SportModeState_().path_point) == 10
    assert len(crc.pack_lowstate(state)) == crc.LOWSTATE_SIZE and len(crc.pack_lowcmd(cmd)) == crc.LOWCMD_SIZE
    assert list(M.LowCmd_.__annotations__)[:7] == ["head", "level_flag", "frame_reserve", "sn", "version",
                                                   "bandwidth", "motor_cmd"]
    cmd.motor_cmd[0].mode, cmd.motor_cmd[0].q, cmd.motor_cmd[0].kp, cmd.motor_cmd[0].kd = 1, 0.5, 20.0, 0.5
    cmd.head, cmd.level_flag = [0xFE, 0xEF], 0xFF
    back = M.LowCmd_.deserialize(cmd.serialize())
    assert crc.lowcmd_crc(back) == 0x697E181C
