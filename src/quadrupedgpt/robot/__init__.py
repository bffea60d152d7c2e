"""The robot body behind one :class:`~quadrupedgpt.robot.base.Robot` protocol: the MuJoCo Go2, later a real Go2."""
