"""Names and numbers of the Go2's DDS interface that both ends must agree on (no ``cyclonedds`` needed).

Topics, the sport service's api ids and the return codes are those of Unitree's published SDK
(``unitree_sdk2_python``: ``go2/sport/sport_api.py``, ``rpc/internal.py``); the ``mode`` and
``gait_type`` numbers of ``SportModeState_`` are those of Unitree's sport-mode documentation.

A sport request (``unitree_api::msg::dds_::Request_``) carries its api id in
``header.identity.api_id``, a request id in ``header.identity.id`` (the client's monotonic clock in ns)
and its arguments as JSON in ``parameter``; ``Move`` and ``Euler`` send ``{"x": .., "y": .., "z": ..}``,
the others ``{}``. ``header.policy.noreply`` set (as ``Move`` sends it): the server does not answer.
The response echoes the identity and puts the return code in ``header.status.code``.
"""

from __future__ import annotations

# -- topics ----------------------------------------------------------------------------------------
LOWSTATE_TOPIC = "rt/lowstate"
LOWCMD_TOPIC = "rt/lowcmd"
SPORT_STATE_TOPIC = "rt/sportmodestate"
SPORT_SERVICE = "sport"
SPORT_REQUEST_TOPIC = f"rt/api/{SPORT_SERVICE}/request"
SPORT_RESPONSE_TOPIC = f"rt/api/{SPORT_SERVICE}/response"
#: the project's own topic: counters of the simulated Go2 (``quadrupedgpt sim-bridge``), not on a robot
BRIDGE_STATUS_TOPIC = "rt/quadrupedgpt/bridge_status"

# -- sport api ids ---------------------------------------------------------------------------------
SPORT_API_IDS: dict[str, int] = {
    "Damp": 1001, "BalanceStand": 1002, "StopMove": 1003, "StandUp": 1004, "StandDown": 1005,
    "RecoveryStand": 1006, "Euler": 1007, "Move": 1008, "Sit": 1009, "RiseSit": 1010, "Hello": 1016,
    "Stretch": 1017,
}
SPORT_API_NAMES: dict[int, str] = {v: k for k, v in SPORT_API_IDS.items()}
#: the api ids that take ``{"x", "y", "z"}`` (Move: vx, vy, vyaw; Euler: roll, pitch, yaw)
XYZ_APIS = frozenset({"Move", "Euler"})
#: requests the client sends without waiting for an answer (``policy.noreply``)
NOREPLY_APIS = frozenset({"Move"})

# -- return codes ----------------------------------------------------------------------------------
OK = 0
ERR_UNKNOWN = 3001
ERR_CLIENT_SEND = 3102
ERR_CLIENT_API_NOT_REG = 3103
ERR_CLIENT_API_TIMEOUT = 3104
ERR_CLIENT_API_NOT_MATCH = 3105
ERR_SERVER_SEND = 3201
ERR_SERVER_INTERNAL = 3202
ERR_SERVER_API_NOT_IMPL = 3203
ERR_SERVER_API_PARAMETER = 3204
ERR_SPORT_SERVER_OVERTIME = 4201
ERR_SPORT_SERVER_NOT_INIT = 4202

# -- SportModeState_.mode and .gait_type -----------------------------------------------------------
MODE_IDLE, MODE_BALANCE_STAND, MODE_POSE, MODE_LOCOMOTION = 0, 1, 2, 3
MODE_LIE_DOWN, MODE_JOINT_LOCK, MODE_DAMPING, MODE_RECOVERY_STAND, MODE_SIT = 5, 6, 7, 8, 10
GAIT_IDLE, GAIT_TROT = 0, 1

# -- LowCmd_ ---------------------------------------------------------------------------------------
LOWCMD_HEAD = (0xFE, 0xEF)   # the two header bytes the Go2 expects
LOWCMD_LEVEL_FLAG = 0xFF     # low-level control
MOTOR_MODE_SERVO = 0x01      # motor_cmd[i].mode: the driver closes the PD loop; 0x00: motor off
N_MOTORS = 20                # slots in LowCmd_/LowState_; the Go2 uses the first 12
