"""``LowCmd_`` to and from the project's :class:`~quadrupedgpt.robot.command.MotorCommand`.

A command's 12 joints (FL, FR, RL, RR x hip, thigh, calf) fill the first 12 of the message's 20 motor
slots in Unitree's order (FR, FL, RR, RL: :data:`~quadrupedgpt.robot.sport_state.UNITREE_JOINTS`), each
in servo mode, with the robot's header bytes and the CRC it checks (:mod:`.crc`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.command import MotorCommand
from quadrupedgpt.robot.go2_dds import messages as M
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.crc import lowcmd_crc
from quadrupedgpt.robot.sport_state import UNITREE_JOINTS


def from_lowcmd(msg: Any) -> MotorCommand:
    """The ``LowCmd_``'s first 12 motors as a :class:`MotorCommand` (our joint order); a motor whose
    mode is not servo gets no torque. RobotError on a bad CRC or values that are not finite."""
    if int(msg.crc) != lowcmd_crc(msg):
        raise RobotError(f"LowCmd_ CRC {int(msg.crc):#010x} does not match its contents ({lowcmd_crc(msg):#010x})")
    cmds = [msg.motor_cmd[int(u)] for u in UNITREE_JOINTS]
    on = np.array([int(c.mode) == api.MOTOR_MODE_SERVO for c in cmds], dtype=float)
    return MotorCommand(q=np.array([c.q for c in cmds]), dq=np.array([c.dq for c in cmds]),
                        kp=on * np.array([c.kp for c in cmds]), kd=on * np.array([c.kd for c in cmds]),
                        tau=on * np.array([c.tau for c in cmds]))


def to_lowcmd(command: MotorCommand) -> Any:
    """A ``LowCmd_`` carrying ``command`` (our joint order), with the robot's header and its CRC."""
    msg = M.LowCmd_()
    msg.head, msg.level_flag = list(api.LOWCMD_HEAD), api.LOWCMD_LEVEL_FLAG
    for k, u in enumerate(UNITREE_JOINTS):
        c = msg.motor_cmd[int(u)]
        c.mode, c.q, c.dq = api.MOTOR_MODE_SERVO, float(command.q[k]), float(command.dq[k])
        c.kp, c.kd, c.tau = float(command.kp[k]), float(command.kd[k]), float(command.tau[k])
    msg.crc = lowcmd_crc(msg)
    return msg
