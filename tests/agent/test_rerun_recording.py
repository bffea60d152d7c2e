"""The Rerun recording of a run, opened and checked with Rerun's own ``rerun rrd print``: the robot's
moving bodies and model, the camera's pinhole and images, the scene, the contact and skill timelines,
and (from a navigation result built from real mapping objects) the maps on the floor and both paths."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from quadrupedgpt import cli

rr = pytest.importorskip("rerun")


def rrd_contents(path: Path) -> str:
    """``rerun rrd print -v`` of a recording: one line per chunk with its entity path and columns."""
    exe = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if exe is None:
        pytest.skip("the `rerun` command of rerun-sdk is not installed beside this Python")
    env = {**os.environ, "RERUN_ANALYTICS": "0"}
    proc = subprocess.run([exe, "rrd", "print", "-v", str(path)], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def entity_columns(text: str) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for line in text.splitlines():
        if " - /" in line and "data columns:" in line:
            entity = line.split(" - ", 1)[1].split(" - data columns:", 1)[0].strip()
            cols = line.split("data columns: [", 1)[1].rstrip("]").split()
            out.setdefault(entity, set()).update(c.split("@")[-1].split(":")[0] for c in cols)
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> dict[str, set[str]]:
    out = tmp_path_factory.mktemp("rerun")
    rrd = out / "run.rrd"
    assert cli.main(["run", "squat down", "--out-dir", str(out), "--no-video", "--rerun", str(rrd)]) == 0
    return entity_columns(rrd_contents(rrd))


def test_robot_model_and_pose(recording):
    bodies = {e for e in recording if e.count("/") == 3 and e.startswith("/world/robot/")}
    assert {"/world/robot/base", "/world/robot/FL_calf", "/world/robot/RR_thigh"} <= bodies and len(bodies) == 13
    assert all("Transform3D" in recording[b] for b in bodies)              # a pose per frame
    shapes = {c for e, cols in recording.items() if e.startswith("/world/robot/") and "/g" in e for c in cols}
    assert "Boxes3D" in shapes and shapes & {"Capsules3D", "Ellipsoids3D"}   # the model's geoms
    assert any("Boxes3D" in cols for e, cols in recording.items() if e.startswith("/world/scene/"))


def test_camera_frustum_images_and_timelines(recording):
    cam = "/world/robot/base/head_camera"
    assert "Pinhole" in recording[cam] and "Image" in recording[cam + "/rgb"]
    assert "DepthImage" in recording[cam + "/depth"]
    assert all("Scalars" in recording[f"/timeline/contact/{leg}"] for leg in ("FL", "FR", "RL", "RR"))
    assert "TextLog" in recording["/timeline/skills"] and "EncodedImage" in recording["/camera/overview"]  # JPEG


def test_maps_and_paths_of_a_navigation(tmp_path):
    """log_navigation with a navigation result's parts (a real InstanceMap, cost and plan)."""
    from quadrupedgpt.agent.rerun import RerunRecorder
    from quadrupedgpt.mapping.geometry import MapGeometry
    from quadrupedgpt.mapping.instance_map import InstanceMap
    from quadrupedgpt.skills.sim_runner import standing_sim

    geo = MapGeometry(size_cells=40, cell_size_m=0.1)
    imap = InstanceMap(geo, ["grass"])
    step = SimpleNamespace(cost_map=SimpleNamespace(cost=np.linspace(0, 1, 1600).reshape(40, 40)),
                           plan=SimpleNamespace(path_rc=np.array([[20.0, 20.0], [20.0, 30.0], [25.0, 35.0]])))
    result = SimpleNamespace(loop=SimpleNamespace(mapper=SimpleNamespace(map=imap)),
                             outcome=SimpleNamespace(last_step=step),
                             monitor=SimpleNamespace(track=SimpleNamespace(trajectory=[(0.0, 0.0, 0.0), (1.0, 0.5, 0.1)])))
    rrd = tmp_path / "nav.rrd"
    rec = RerunRecorder(rr, standing_sim(), None, str(rrd))
    rec.start()
    rec.on_step(None)
    rec.log_navigation(result)
    rr.disconnect()
    got = entity_columns(rrd_contents(rrd))
    assert "Mesh3D" in got["/world/maps/semantic"] and "Mesh3D" in got["/world/maps/cost"]
    assert "LineStrips3D" in got["/world/paths/planned"] and "LineStrips3D" in got["/world/paths/walked"]


def test_the_maps_are_cut_to_the_room_and_the_cost_map_lies_beside_it():
    """A 4 m map (40 cells of 0.1 m about the origin) under a 2 m room: the cells within 0.5 m of the
    room, x and y in [-1.5, 1.5] m, are columns and rows 4..35 (cell k's centre at (k - 19.5) 0.1 m)."""
    from quadrupedgpt.agent.rerun import _room_window
    from quadrupedgpt.mapping.geometry import MapGeometry

    geo = MapGeometry(size_cells=40, cell_size_m=0.1)
    room = SimpleNamespace(bounds=(np.array([-1.0, -1.0]), np.array([1.0, 1.0])))
    assert _room_window(geo, room) == ((4, 36), (4, 36))
    assert _room_window(geo, None) == ((0, 40), (0, 40))
    far = SimpleNamespace(bounds=(np.array([10.0, 10.0]), np.array([12.0, 12.0])))
    assert _room_window(geo, far) == ((0, 40), (0, 40))             # no overlap: the whole map
