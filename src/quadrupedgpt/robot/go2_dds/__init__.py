"""The Go2's own DDS interface, defined in the project: message types, the LowCmd CRC, the sport API.

The robot (and Unitree's ``unitree_sdk2py``) speak CycloneDDS with the IDL types of Unitree's
``unitree_go`` and ``unitree_api`` packages. :mod:`.messages` declares the same types (the same DDS type
names, members, order and array sizes) on the ``cyclonedds`` Python binding, so the project talks to a
real Go2, to ``unitree_sdk2py`` and to the simulated Go2 of ``quadrupedgpt sim-bridge`` without the SDK.

| module | holds | needs ``cyclonedds`` |
|---|---|---|
| :mod:`.sport_api` | topic names, sport api ids, return codes, mode numbers | no |
| :mod:`.crc` | the robot's CRC32 of ``LowCmd_`` / ``LowState_`` over their packed C layout | no |
| :mod:`.messages` | the IDL types as ``cyclonedds.idl.IdlStruct`` dataclasses | yes |
| :mod:`.transport` | a participant on one network interface; readers and writers | yes |
| :mod:`.sport_client` | the sport service's client (request/response) over these types | yes |

``cyclonedds`` (the ``[go2]`` extra) is imported only by the modules that need it, through
:func:`.transport.require_cyclonedds`, which raises :class:`~quadrupedgpt.errors.RobotError` with the
install command when it is missing.
"""
