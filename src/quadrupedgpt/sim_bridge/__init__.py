"""The simulated Go2 behind the robot's own DDS interface (``quadrupedgpt sim-bridge``).

:mod:`.server` runs the MuJoCo Go2 in a world in real time and serves ``rt/lowstate``,
``rt/sportmodestate``, the sport service and ``rt/lowcmd`` with the types of
:mod:`quadrupedgpt.robot.go2_dds`; :mod:`.motions` says what each sport request makes the body do (the
simulated skills' own motions, the project's MPC for ``Move``); :mod:`.messages` fills the messages from
the simulation; :mod:`.cli` is the command.
"""
