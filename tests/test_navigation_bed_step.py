"""The Go2 walks onto and off the 0.20 m soft bed of bed_grass_clothes on its own senses (estimated
state, perceived elevation map), with the gait chosen as the navigation loop chooses it: the
uneven-ground preset (0.13 m swing) stalled at the edge; high_step, picked from the step seen ahead on
the elevation map, crosses (ground truth: the base entered and left the bed's footprint)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.navigation.gaits import (
    STEP_LOOKAHEAD_M,
    GaitBlender,
    PresetGaits,
    benchmark_terrain,
    rise_ahead,
)
from quadrupedgpt.navigation.session import world_senses, world_sim
from quadrupedgpt.navigation.through import truth_crossings
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.scenarios import make_world


def test_the_go2_steps_onto_and_off_the_bed_with_the_gait_the_step_ahead_picks():
    world = make_world("bed_grass_clothes", 0)
    sim = world_sim(world, start=(1.65, 3.03, 0.05))
    senses = world_senses(sim, world)
    runner = SimSkillRunner(sim, senses=senses)
    ground = senses.ground_height
    ctrl = MPCController(ground_height=ground, joint_damping=sim.joint_damping, speed_limit=senses.speed_limit)
    gaits, state = PresetGaits(), runner.sensed()
    blender = GaitBlender(gaits.params_for("flat"), 0.6)
    ctrl.reset(state, blender.current)
    floor = float(ground(np.array([state.base_pos[0]]), np.array([state.base_pos[1]]))[0])
    chosen, v, k = [], [0.0], [0]

    def compute(s):
        if k[0] % 4 == 0:                                    # the loop's 50 Hz gait check
            x, y, yaw = float(s.base_pos[0]), float(s.base_pos[1]), float(s.rpy[2])
            raised = float(ground(np.array([x]), np.array([y]))[0]) - floor
            terrain = benchmark_terrain("floor", rise_ahead(ground, x, y, yaw), raised,
                                        rise_ahead(ground, x, y, yaw, STEP_LOOKAHEAD_M))
            if not chosen or chosen[-1] != terrain:
                chosen.append(terrain)
            blender.set_target(gaits.params_for(terrain))
            blender.advance(4 * sim.control_dt_s)
        k[0] += 1
        v[0] = min(0.35, v[0] + sim.control_dt_s)
        wz = float(np.clip(-1.5 * s.rpy[2] - (s.base_pos[1] - 3.0), -0.3, 0.3))
        ctrl.latency_s = senses.latency_s
        return ctrl.compute(s, VelocityCommand(vx=v[0], vy=0.0, wz=wz), blender.current)

    track = []
    for _ in range(55):                                       # 11 s
        log = runner.drive(compute, 0.2)
        assert not (log.fell or log.unstable), (log.fell or log.unstable, chosen)
        track.append(sim.state().base_pos[:2].copy())
    [bed] = world.footprints("bed").values()
    crossed = truth_crossings({"bed": [bed]}, ["bed"], np.array(track))["bed"]
    assert crossed["entered"] and crossed["exited"], (crossed, chosen, np.round(track[::5], 2).tolist())
    assert "high_step" in chosen and chosen[-1] == "flat"        # on the floor again past the bed
