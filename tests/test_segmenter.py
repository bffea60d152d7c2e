"""The oracle segmenter against the rendered segmentation, label parsing, and the registry."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.perception.camera import Camera
from quadrupedgpt.perception.camera_pose import look_at
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.perception.oracle import OracleSegmenter
from quadrupedgpt.perception.queries import parse_query
from quadrupedgpt.perception.segmenter import SEGMENTERS, Segmenter, make_segmenter, split_instances
from quadrupedgpt.world.scenarios import make_world


@pytest.fixture(scope="module")
def scene() -> tuple[RGBDFrame, dict]:
    """The example-task room seen from above the bed, looking at the three piles of clothes."""
    world = make_world("bed_grass_clothes")
    model = world.build()
    with Camera(model, world.label_table(model), width=96, height=72) as cam:
        frame = cam.render(cam_to_world=look_at((3.0, 3.0, 4.0), (6.0, 3.0, 0.0)))
    uids = {(i.category, i.attributes["colour"]): u for u, i in world.instances.items()}
    return frame, uids


def test_parse_query_finds_category_and_attributes() -> None:
    assert parse_query("the blue clothes") == parse_query("the blue clothes")
    q = parse_query("The Blue Clothes")
    assert (q.category, q.attributes) == ("clothes", ("blue",))
    assert parse_query("couches").category == "sofa"
    assert parse_query("boxes").category == "box"
    assert parse_query("potted plant").category == "plant"
    assert parse_query("a gray staircase").attributes == ("grey",)
    assert parse_query("unicorn").category is None
    with pytest.raises(PerceptionError):
        parse_query("   ")


def test_oracle_mask_equals_the_rendered_segment(scene) -> None:
    frame, uids = scene
    blue, red, yellow = (uids[("clothes", c)] for c in ("blue", "red", "yellow"))
    assert all(np.any(frame.seg_ids == u) for u in (blue, red, yellow))
    masks = OracleSegmenter().segment(frame, ["blue clothes", "clothes", "Red clothing", "bed", "grass"])
    np.testing.assert_array_equal(masks["blue clothes"], frame.seg_ids == blue)
    np.testing.assert_array_equal(masks["Red clothing"], frame.seg_ids == red)
    np.testing.assert_array_equal(masks["clothes"], np.isin(frame.seg_ids, [blue, red, yellow]))
    np.testing.assert_array_equal(masks["bed"], frame.seg_ids == uids[("bed", "white")])
    assert masks["grass"].sum() > 100 and masks["bed"].dtype == bool


def test_oracle_instances_and_unknown_labels(scene) -> None:
    frame, uids = scene
    oracle = OracleSegmenter()
    inst = oracle.segment_instances(frame, ["clothes"])["clothes"]
    assert sorted(inst) == sorted(uids[("clothes", c)] for c in ("blue", "red", "yellow"))
    out = oracle.segment(frame, ["unicorn", "purple clothes"])
    assert not out["unicorn"].any() and not out["purple clothes"].any()
    with pytest.raises(PerceptionError, match="no known category"):
        OracleSegmenter(strict=True).segment(frame, ["unicorn"])
    with pytest.raises(PerceptionError, match="sequence"):
        oracle.segment(frame, "bed")
    with pytest.raises(PerceptionError, match="seg_ids"):
        oracle.segment(RGBDFrame(frame.rgb, frame.depth, frame.intrinsics, frame.cam_to_world), ["bed"])


def test_split_instances_orders_components_by_size() -> None:
    m = np.zeros((10, 10), bool)
    m[0:2, 0:2] = True
    m[5:9, 5:9] = True
    m[9, 0] = True
    parts = split_instances(m, min_pixels=2)
    assert [p.sum() for p in parts] == [16, 4]
    assert split_instances(np.zeros((3, 3), bool)) == []


def test_registry_builds_segmenters_by_name() -> None:
    assert set(SEGMENTERS) == {"oracle", "clipseg"}
    assert isinstance(make_segmenter("oracle"), Segmenter)
    with pytest.raises(ConfigError, match="unknown segmenter"):
        make_segmenter("seem")
