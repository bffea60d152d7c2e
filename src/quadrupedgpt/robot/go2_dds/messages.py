"""The Go2's DDS message types as ``cyclonedds`` IDL structs (needs the ``[go2]`` extra).

Each class carries the DDS type name of Unitree's IDL (the binding writes ``unitree_go.msg.dds_.X`` as
``unitree_go::msg::dds_::X`` on the wire), its members in the IDL's order with the IDL's types and array
sizes, final extensibility and sequential member ids, as the robot's firmware and ``unitree_sdk2py``
declare them: readers and writers of either side match these. Every member has a zero default, so
``LowCmd_()`` is a valid, all-zero message.

(No ``from __future__ import annotations`` here: the binding reads the annotations as types.)

``BridgeStatus_`` is the project's own (``quadrupedgpt::msg::dds_``): counters of the simulated Go2.
"""

from dataclasses import dataclass, field

from quadrupedgpt.robot.go2_dds.sport_api import N_MOTORS
from quadrupedgpt.robot.go2_dds.transport import require_cyclonedds

require_cyclonedds()
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import autoid, final
from cyclonedds.idl.types import (
    array,
    float32,
    float64,
    int16,
    int32,
    int64,
    sequence,
    uint8,
    uint16,
    uint32,
    uint64,
)

GO = "unitree_go.msg.dds_."
API = "unitree_api.msg.dds_."


def _zeros(n: int):
    """A default factory: a list of ``n`` zeros."""
    return lambda: [0] * n


def _each(cls: type, n: int):
    """A default factory: ``n`` default instances of ``cls``."""
    return lambda: [cls() for _ in range(n)]


# -- unitree_go::msg::dds_ -------------------------------------------------------------------------
@dataclass
@final
@autoid("sequential")
class TimeSpec_(IdlStruct, typename=GO + "TimeSpec_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
@final
@autoid("sequential")
class IMUState_(IdlStruct, typename=GO + "IMUState_"):
    quaternion: array[float32, 4] = field(default_factory=lambda: [1.0, 0.0, 0.0, 0.0])   # w, x, y, z
    gyroscope: array[float32, 3] = field(default_factory=_zeros(3))          # rad/s, body frame
    accelerometer: array[float32, 3] = field(default_factory=_zeros(3))      # m/s², body frame (specific force)
    rpy: array[float32, 3] = field(default_factory=_zeros(3))                # rad
    temperature: uint8 = 0


@dataclass
@final
@autoid("sequential")
class MotorState_(IdlStruct, typename=GO + "MotorState_"):
    mode: uint8 = 0
    q: float32 = 0.0
    dq: float32 = 0.0
    ddq: float32 = 0.0
    tau_est: float32 = 0.0
    q_raw: float32 = 0.0
    dq_raw: float32 = 0.0
    ddq_raw: float32 = 0.0
    temperature: uint8 = 0
    lost: uint32 = 0
    reserve: array[uint32, 2] = field(default_factory=_zeros(2))


@dataclass
@final
@autoid("sequential")
class MotorCmd_(IdlStruct, typename=GO + "MotorCmd_"):
    mode: uint8 = 0
    q: float32 = 0.0
    dq: float32 = 0.0
    tau: float32 = 0.0
    kp: float32 = 0.0
    kd: float32 = 0.0
    reserve: array[uint32, 3] = field(default_factory=_zeros(3))


@dataclass
@final
@autoid("sequential")
class BmsState_(IdlStruct, typename=GO + "BmsState_"):
    version_high: uint8 = 0
    version_low: uint8 = 0
    status: uint8 = 0
    soc: uint8 = 0
    current: int32 = 0
    cycle: uint16 = 0
    bq_ntc: array[uint8, 2] = field(default_factory=_zeros(2))
    mcu_ntc: array[uint8, 2] = field(default_factory=_zeros(2))
    cell_vol: array[uint16, 15] = field(default_factory=_zeros(15))


@dataclass
@final
@autoid("sequential")
class BmsCmd_(IdlStruct, typename=GO + "BmsCmd_"):
    off: uint8 = 0
    reserve: array[uint8, 3] = field(default_factory=_zeros(3))


@dataclass
@final
@autoid("sequential")
class LowState_(IdlStruct, typename=GO + "LowState_"):
    head: array[uint8, 2] = field(default_factory=_zeros(2))
    level_flag: uint8 = 0
    frame_reserve: uint8 = 0
    sn: array[uint32, 2] = field(default_factory=_zeros(2))
    version: array[uint32, 2] = field(default_factory=_zeros(2))
    bandwidth: uint16 = 0
    imu_state: IMUState_ = field(default_factory=IMUState_)
    motor_state: array[MotorState_, N_MOTORS] = field(default_factory=_each(MotorState_, N_MOTORS))
    bms_state: BmsState_ = field(default_factory=BmsState_)
    foot_force: array[int16, 4] = field(default_factory=_zeros(4))
    foot_force_est: array[int16, 4] = field(default_factory=_zeros(4))
    tick: uint32 = 0
    wireless_remote: array[uint8, 40] = field(default_factory=_zeros(40))
    bit_flag: uint8 = 0
    adc_reel: float32 = 0.0
    temperature_ntc1: uint8 = 0
    temperature_ntc2: uint8 = 0
    power_v: float32 = 0.0
    power_a: float32 = 0.0
    fan_frequency: array[uint16, 4] = field(default_factory=_zeros(4))
    reserve: uint32 = 0
    crc: uint32 = 0


@dataclass
@final
@autoid("sequential")
class LowCmd_(IdlStruct, typename=GO + "LowCmd_"):
    head: array[uint8, 2] = field(default_factory=_zeros(2))
    level_flag: uint8 = 0
    frame_reserve: uint8 = 0
    sn: array[uint32, 2] = field(default_factory=_zeros(2))
    version: array[uint32, 2] = field(default_factory=_zeros(2))
    bandwidth: uint16 = 0
    motor_cmd: array[MotorCmd_, N_MOTORS] = field(default_factory=_each(MotorCmd_, N_MOTORS))
    bms_cmd: BmsCmd_ = field(default_factory=BmsCmd_)
    wireless_remote: array[uint8, 40] = field(default_factory=_zeros(40))
    led: array[uint8, 12] = field(default_factory=_zeros(12))
    fan: array[uint8, 2] = field(default_factory=_zeros(2))
    gpio: uint8 = 0
    reserve: uint32 = 0
    crc: uint32 = 0


@dataclass
@final
@autoid("sequential")
class PathPoint_(IdlStruct, typename=GO + "PathPoint_"):
    t_from_start: float32 = 0.0
    x: float32 = 0.0
    y: float32 = 0.0
    yaw: float32 = 0.0
    vx: float32 = 0.0
    vy: float32 = 0.0
    vyaw: float32 = 0.0


@dataclass
@final
@autoid("sequential")
class SportModeState_(IdlStruct, typename=GO + "SportModeState_"):
    stamp: TimeSpec_ = field(default_factory=TimeSpec_)
    error_code: uint32 = 0
    imu_state: IMUState_ = field(default_factory=IMUState_)
    mode: uint8 = 0
    progress: float32 = 0.0
    gait_type: uint8 = 0
    foot_raise_height: float32 = 0.0
    position: array[float32, 3] = field(default_factory=_zeros(3))
    body_height: float32 = 0.0
    velocity: array[float32, 3] = field(default_factory=_zeros(3))
    yaw_speed: float32 = 0.0
    range_obstacle: array[float32, 4] = field(default_factory=_zeros(4))
    foot_force: array[int16, 4] = field(default_factory=_zeros(4))
    foot_position_body: array[float32, 12] = field(default_factory=_zeros(12))
    foot_speed_body: array[float32, 12] = field(default_factory=_zeros(12))
    path_point: array[PathPoint_, 10] = field(default_factory=_each(PathPoint_, 10))


# -- unitree_api::msg::dds_ ------------------------------------------------------------------------
@dataclass
@final
@autoid("sequential")
class RequestIdentity_(IdlStruct, typename=API + "RequestIdentity_"):
    id: int64 = 0
    api_id: int64 = 0


@dataclass
@final
@autoid("sequential")
class RequestLease_(IdlStruct, typename=API + "RequestLease_"):
    id: int64 = 0


@dataclass
@final
@autoid("sequential")
class RequestPolicy_(IdlStruct, typename=API + "RequestPolicy_"):
    priority: int32 = 0
    noreply: bool = False


@dataclass
@final
@autoid("sequential")
class RequestHeader_(IdlStruct, typename=API + "RequestHeader_"):
    identity: RequestIdentity_ = field(default_factory=RequestIdentity_)
    lease: RequestLease_ = field(default_factory=RequestLease_)
    policy: RequestPolicy_ = field(default_factory=RequestPolicy_)


@dataclass
@final
@autoid("sequential")
class Request_(IdlStruct, typename=API + "Request_"):
    header: RequestHeader_ = field(default_factory=RequestHeader_)
    parameter: str = ""
    binary: sequence[uint8] = field(default_factory=list)


@dataclass
@final
@autoid("sequential")
class ResponseStatus_(IdlStruct, typename=API + "ResponseStatus_"):
    code: int32 = 0


@dataclass
@final
@autoid("sequential")
class ResponseHeader_(IdlStruct, typename=API + "ResponseHeader_"):
    identity: RequestIdentity_ = field(default_factory=RequestIdentity_)
    status: ResponseStatus_ = field(default_factory=ResponseStatus_)


@dataclass
@final
@autoid("sequential")
class Response_(IdlStruct, typename=API + "Response_"):
    header: ResponseHeader_ = field(default_factory=ResponseHeader_)
    data: str = ""
    binary: sequence[uint8] = field(default_factory=list)


# -- the project's own -----------------------------------------------------------------------------
@dataclass
@final
@autoid("sequential")
class BridgeStatus_(IdlStruct, typename="quadrupedgpt.msg.dds_.BridgeStatus_"):
    """What the simulated Go2 counted since it started (wall-clock seconds, message counts)."""

    wall_s: float64 = 0.0
    sim_s: float64 = 0.0
    lowstate_sent: uint64 = 0
    sportstate_sent: uint64 = 0
    lowcmd_accepted: uint64 = 0
    lowcmd_bad_crc: uint64 = 0
    requests: uint64 = 0
    overruns: uint64 = 0
    control: str = ""          # what drives the simulated motors now: a sport motion, "walk", "lowcmd", ...
