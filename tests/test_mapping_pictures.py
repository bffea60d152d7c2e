"""Pictures of the map: the colours say what the map holds, and the PNG is written."""

import numpy as np

from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.mapping.pictures import (
    FREE,
    OBSTACLE,
    UNKNOWN,
    category_colours,
    save_map_figure,
    semantic_rgb,
)


def test_semantic_picture_colours_each_layer_and_writes_a_png(tmp_path):
    m = InstanceMap(MapGeometry(40, 0.05))
    m.explored[5:35, 5:35] = True
    m.obstacle_voxels[5:35, 5] = 3
    mem = InstanceMemory(m)
    mem.add("grass", np.array([20 * 40 + c for c in range(10, 20)]))
    mem.add("sofa", np.array([30 * 40 + 30]))
    m.set_position(np.array([0.0, 0.0]))
    img = semantic_rgb(m)
    colours = category_colours(m.categories)
    assert tuple(img[0, 0]) == UNKNOWN and tuple(img[10, 10]) == FREE and tuple(img[10, 5]) == OBSTACLE
    assert tuple(img[20, 15]) == colours["grass"] and tuple(img[30, 30]) == colours["sofa"]
    assert colours["grass"] != colours["sofa"]
    assert tuple(img[20, 20]) == (220, 20, 20)       # the robot, at the centre cell
    cost = np.zeros((40, 40))
    cost[:, 5] = 1.0
    out = save_map_figure(tmp_path / "map.png", m, cost, np.array([[20.0, 20.0], [30.0, 10.0]]), title="t")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 5000


def test_a_category_has_the_same_colour_in_every_run_whatever_else_the_map_holds():
    alone = category_colours(["bed"])["bed"]
    assert category_colours(["sofa", "grass", "bed"])["bed"] == alone == (148, 103, 189)
    # a name outside the fixed table: chosen by a checksum of the name, not by its position
    assert category_colours(["zebra", "bed"])["zebra"] == category_colours(["bed", "cat", "zebra"])["zebra"]
