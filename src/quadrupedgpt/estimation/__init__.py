"""What the robot knows of itself and the ground, from its own sensors only.

``state``: the base state (pose, velocities) estimated from the IMU, the joint encoders and the foot
contact sensors. ``elevation``: a robot-centred 2.5D height map fused from depth images and the
estimated pose. Simulator truth never enters here; it belongs to judges and labelled ablations.
"""
