"""Configuration of the closed navigation loop (rates in Hz, times in s, distances in m)."""

from __future__ import annotations

from dataclasses import dataclass, field

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.planning.follow import FollowConfig
from quadrupedgpt.planning.navigator import NavigatorConfig


@dataclass(frozen=True)
class NavConfig:
    """``camera_hz``: frames rendered and mapped; the navigator replans every ``plan_every`` frames;
    ``command_hz``: velocity commands (and gait checks) to the controller, which runs at the physics
    rate. The map is centred on the start and reaches ``map_margin_m`` past the world's farthest
    corner. ``sensing``: what the robot's controllers read (default: the elevation map from its depth
    camera and the estimated state; ``ground="truth"`` / ``"blind"``, ``state="truth"`` are ablations).
    ``max_recoveries``: stand_up attempts after a fall before the episode fails. At the end the
    controller walks in place for ``settle_s`` and then on, for at most ``feet_down_s``, until all four
    feet touch: a trot stopped mid-step stands on one diagonal pair with the other swinging, and a
    posture change from there can tip the robot over."""

    camera_hz: float = 5.0
    plan_every: int = 2
    command_hz: float = 50.0
    image_width: int = 160
    image_height: int = 120
    timeout_s: float = 60.0
    success_radius_m: float = 0.5
    max_recoveries: int = 1
    sensing: SensingConfig = field(default_factory=SensingConfig)
    accel_mps2: float = 1.0
    yaw_accel_rps2: float = 4.0
    blend_s: float = 0.6
    terrain_lookahead_m: float = 0.25
    switch_dwell_s: float = 0.25
    settle_s: float = 0.4
    feet_down_s: float = 0.5
    follow: FollowConfig = field(default_factory=FollowConfig)
    # the navigator stops inside the success radius: its goal cells are the map's, a few cm off the
    # ground truth, and a posture change after the walk moves the base (sitting: ~6 cm back). It plans to
    # cells a little nearer than it stops; impassable goals leave the ring between the 0.3 m inflation
    # and 0.37 m
    navigator: NavigatorConfig = field(default_factory=lambda: NavigatorConfig(success_radius_m=0.4,
                                                                               goal_radius_m=0.37))
    map_margin_m: float = 1.0
    # the area a walk may explore and use: the world's extent (walls included) plus this margin; past
    # it the map reads explored and impassable (navigation/edges.py). 0.2 m, under the 0.3 m inflation:
    # a door that opens onto the world's edge leads nowhere
    area_margin_m: float = 0.2
    scan_wz_rps: float = 1.0        # the look-around turn before giving up (rad/s)
    scan_spacing_m: float = 1.0
    edge_margin_m: float = 0.25

    def __post_init__(self) -> None:
        if not 0 < self.camera_hz <= self.command_hz <= 200:
            raise ConfigError(f"need 0 < camera_hz <= command_hz <= 200 Hz, got {self.camera_hz}, "
                              f"{self.command_hz}")
        if self.settle_s < 0 or self.feet_down_s < 0:
            raise ConfigError(f"settle_s and feet_down_s must be >= 0, got {self.settle_s}, {self.feet_down_s}")
        if self.scan_wz_rps <= 0 or self.scan_spacing_m < 0:
            raise ConfigError(f"need scan_wz_rps > 0 and scan_spacing_m >= 0, got {self.scan_wz_rps}, "
                              f"{self.scan_spacing_m}")
        if self.area_margin_m < 0 or self.map_margin_m < self.area_margin_m:
            raise ConfigError(f"need 0 <= area_margin_m <= map_margin_m, got {self.area_margin_m}, "
                              f"{self.map_margin_m}")
        if self.timeout_s <= 0 or self.plan_every < 1 or self.max_recoveries < 0:
            raise ConfigError("timeout_s must be > 0, plan_every >= 1 and max_recoveries >= 0")
