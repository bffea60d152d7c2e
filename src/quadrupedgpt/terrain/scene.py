"""Putting a terrain into a MuJoCo scene: the ground geom, a skybox, a checker material and lights."""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.grid import HeightGrid

if TYPE_CHECKING:
    from quadrupedgpt.terrain.base import Terrain

GROUND_NAME = "terrain"
MATERIAL_NAME = "terrain_checker"
BASE_DEPTH_M = 1.0
CHECKER_SIZE_M = 1.0
GROUND_FRICTION = (1.0, 0.005, 0.0001)


def _check_free(spec: mujoco.MjSpec, kind: str, name: str) -> None:
    if getattr(spec, kind)(name) is not None:
        raise TerrainError(
            f"the scene already has a {kind} named {name!r}; add a terrain to a scene only once"
        )


def add_assets_and_lights(spec: mujoco.MjSpec, terrain: Terrain) -> str:
    """Add a gradient skybox (unless the scene has one), the ground checker material and two lights.

    Returns the name of the ground material. The checker squares are ``CHECKER_SIZE_M`` on a side.
    """
    _check_free(spec, "material", MATERIAL_NAME)
    has_skybox = any(t.type == mujoco.mjtTexture.mjTEXTURE_SKYBOX for t in spec.textures)
    if not has_skybox:
        spec.add_texture(
            name="terrain_skybox",
            type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
            rgb1=[0.55, 0.72, 0.9],
            rgb2=[0.95, 0.97, 1.0],
            width=256,
            height=1536,
        )
    spec.add_texture(
        name="terrain_checker",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.62, 0.6, 0.56],
        rgb2=[0.45, 0.43, 0.4],
        mark=mujoco.mjtMark.mjMARK_EDGE,
        markrgb=[0.3, 0.3, 0.3],
        width=256,
        height=256,
    )
    material = spec.add_material(name=MATERIAL_NAME, texuniform=True, reflectance=0.0)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "terrain_checker"
    # With texuniform, MuJoCo draws one checker square per 1 / texrepeat metres (seen in renders).
    material.texrepeat = [1.0 / CHECKER_SIZE_M, 1.0 / CHECKER_SIZE_M]
    top = terrain.heights().heights.max() + 10.0
    spec.worldbody.add_light(
        name="terrain_sun",
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        pos=[0.0, 0.0, top],
        dir=[-0.6, -0.3, -1.0],  # low, from ahead of the start: risers facing it stand out
        diffuse=[0.75, 0.75, 0.75],
        specular=[0.1, 0.1, 0.1],
        castshadow=False,  # shadows over a 12 m height field speckle (shadow acne) under Mesa's llvmpipe
    )
    spec.worldbody.add_light(
        name="terrain_fill",
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        pos=[0.0, 0.0, top],
        dir=[0.5, 0.4, -1.0],
        diffuse=[0.2, 0.2, 0.2],
        specular=[0.0, 0.0, 0.0],
        castshadow=False,
    )
    spec.visual.headlight.ambient = [0.3, 0.3, 0.3]
    spec.visual.headlight.diffuse = [0.15, 0.15, 0.15]
    return MATERIAL_NAME


def add_plane(spec: mujoco.MjSpec, material: str) -> mujoco.MjsGeom:
    """Add an infinite ground plane at z = 0."""
    _check_free(spec, "geom", GROUND_NAME)
    return spec.worldbody.add_geom(
        name=GROUND_NAME,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 0.05],  # drawn to the horizon
        material=material,
        friction=list(GROUND_FRICTION),
    )


def add_height_field(spec: mujoco.MjSpec, grid: HeightGrid, material: str) -> mujoco.MjsGeom:
    """Add ``grid`` as a MuJoCo height field geom whose surface is exactly ``grid.height_at``.

    MuJoCo rescales hfield data to [0, 1] and places it at ``geom_z + size[2] * data``; so the data is
    ``(h - h_min) / (h_max - h_min)``, ``size[2] = h_max - h_min`` and the geom sits at ``z = h_min``.
    The solid extends ``BASE_DEPTH_M`` below the lowest point.
    """
    _check_free(spec, "hfield", GROUND_NAME)
    _check_free(spec, "geom", GROUND_NAME)
    heights = grid.heights
    low, high = float(heights.min()), float(heights.max())
    span = high - low
    data = (heights - low) / span if span > 0.0 else np.zeros_like(heights)
    rows, cols = heights.shape
    spec.add_hfield(
        name=GROUND_NAME,
        size=[grid.half_extent_m, grid.half_extent_m, max(span, 1e-3), BASE_DEPTH_M],
        nrow=rows,
        ncol=cols,
        userdata=data.ravel().tolist(),
    )
    return spec.worldbody.add_geom(
        name=GROUND_NAME,
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=GROUND_NAME,
        pos=[0.0, 0.0, low],
        material=material,
        friction=list(GROUND_FRICTION),
    )


Box = tuple[float, float, float, float, float, float]   # x_min, x_max, y_min, y_max, z_min, z_max


def square_ring(d_out: float, d_in: float, z_min: float, z_max: float) -> list[Box]:
    """The square annulus ``d_in < max(|x|, |y|) <= d_out`` as four boxes (two full-width, two short)."""
    return [(-d_out, d_out, d_in, d_out, z_min, z_max), (-d_out, d_out, -d_out, -d_in, z_min, z_max),
            (d_in, d_out, -d_in, d_in, z_min, z_max), (-d_out, -d_in, -d_in, d_in, z_min, z_max)]


def add_boxes(spec: mujoco.MjSpec, boxes: list[Box], material: str, prefix: str = "") -> mujoco.MjsGeom:
    """Add static box geoms: the ground itself (``terrain``, ``terrain_1``, ...) or, with ``prefix``,
    boxes on it (``<prefix>_0``, ...); returns the first."""
    _check_free(spec, "geom", GROUND_NAME if not prefix else f"{prefix}_0")
    geoms = []
    for i, (x0, x1, y0, y1, z0, z1) in enumerate(boxes):
        if x1 - x0 <= 0 or y1 - y0 <= 0 or z1 - z0 <= 0:
            raise TerrainError(f"empty ground box {(x0, x1, y0, y1, z0, z1)}")
        geoms.append(spec.worldbody.add_geom(
            name=f"{prefix}_{i}" if prefix else GROUND_NAME if i == 0 else f"{GROUND_NAME}_{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[(x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2],
            pos=[(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2],
            material=material,
            friction=list(GROUND_FRICTION),
        ))
    return geoms[0]
