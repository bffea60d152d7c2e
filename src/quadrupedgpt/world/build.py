"""Turn a world spec into MuJoCo: :class:`World` holds the instances and builds ``MjSpec`` / ``MjModel``.

Every world geom is named ``w<uid>/<category>/<part>`` (for example ``w7/chair/leg0``); the
:class:`LabelTable` of a compiled model maps geom ids to uids by that name, so robots or other specs
attached to the world (with their own prefixes) keep working. All world geoms are static (children
of the world body). A free camera named ``free`` (see :func:`add_free_camera`) is moved by the
camera module without touching the model.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from quadrupedgpt.world.footprint import Footprint
from quadrupedgpt.world.layout import Instance, lay_out, world_bounds
from quadrupedgpt.world.parts import Part
from quadrupedgpt.world.spec import WorldSpec

FREE_CAMERA = "free"
_GEOM_TYPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
               "sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "hfield": mujoco.mjtGeom.mjGEOM_HFIELD,
               "plane": mujoco.mjtGeom.mjGEOM_PLANE}
_NAME = re.compile(r"w(\d+)/([a-z_]+)/[^/]+$")


@dataclass(frozen=True)
class LabelTable:
    """``geom_uid[g]``: the instance uid of geom ``g`` (0 for geoms that belong to no instance, such as
    the robot); ``labels[uid] = (category, uid, attributes)`` as :class:`RGBDFrame` expects."""

    geom_uid: np.ndarray
    labels: Mapping[int, tuple[str, int, dict]]


def add_free_camera(spec: mujoco.MjSpec, name: str = FREE_CAMERA, fovy_deg: float = 58.0) -> None:
    """Add a camera on the world body; its pose is set per render by the camera module."""
    spec.worldbody.add_camera(name=name, pos=[0.0, 0.0, 1.0], fovy=fovy_deg)


def _add_part(spec: mujoco.MjSpec, uid: int, category: str, part: Part) -> None:
    name = f"w{uid}/{category}/{part.name}"
    kw: dict = {"name": name, "type": _GEOM_TYPES[part.kind], "pos": list(part.pos),
                "quat": list(part.quat), "rgba": list(part.rgba)}
    if part.hfield is not None:
        hf = part.hfield
        hname = f"hf{uid}_{part.name}"
        spec.add_hfield(name=hname, size=[hf.rx_m, hf.ry_m, hf.top_m, hf.base_m], nrow=hf.heights.shape[0],
                        ncol=hf.heights.shape[1], userdata=hf.heights.ravel().tolist())
        kw["hfieldname"] = hname
    else:
        kw["size"] = list(part.size) + [0.0] * (3 - len(part.size))
    if part.kind == "plane":
        kw["material"] = "world_floor_grid"
    g = spec.worldbody.add_geom(**kw)
    if part.friction is not None:
        g.friction = list(part.friction)
    if part.solref is not None:
        g.solref = list(part.solref)
    if part.solimp is not None:
        g.solimp = list(part.solimp)


class World:
    """A laid-out world: ``instances`` by uid, ``spec`` the declarative description."""

    def __init__(self, spec: WorldSpec):
        self.spec = spec
        self.instances: dict[int, Instance] = lay_out(spec)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def labels(self) -> dict[int, tuple[str, int, dict]]:
        """uid -> (category, uid, attributes)."""
        return {u: (i.category, u, dict(i.attributes)) for u, i in self.instances.items()}

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min_xy, max_xy) in m of the rooms, walls, patches and objects (the floor extends further)."""
        return world_bounds(self.spec)

    def footprints(self, category: str | None = None) -> dict[int, Footprint]:
        """Ground-truth footprints by uid, optionally of one category only."""
        return {u: i.footprint for u, i in self.instances.items() if category in (None, i.category)}

    def to_spec(self, free_camera: bool = True) -> mujoco.MjSpec:
        """A fresh ``MjSpec`` of the world (a robot can be attached to it before compiling)."""
        spec = mujoco.MjSpec()
        spec.modelname = f"world_{self.name}"
        self.add_to_spec(spec, free_camera)
        return spec

    def add_to_spec(self, spec: mujoco.MjSpec, free_camera: bool = False) -> None:
        """Add the world's geoms, light and render settings to ``spec`` (for example the robot's:
        ``robot.sim.build_model(add_scene=world.add_to_spec)``); the same interface as a terrain."""
        lo, hi = self.bounds
        extent = float(max(np.max(hi - lo), 2.0))
        spec.stat.extent = extent
        spec.visual.map.znear = 0.02 / extent   # near plane 2 cm, far plane 60 m
        spec.visual.map.zfar = 60.0 / extent
        spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
        spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
        spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
        spec.add_texture(name="world_floor_grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.80, 0.74, 0.62],
                         rgb2=[0.74, 0.68, 0.56], width=64, height=64)
        spec.add_texture(name="world_sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.62, 0.76, 0.92],
                         rgb2=[0.95, 0.96, 1.0], width=64, height=64)
        mat = spec.add_material(name="world_floor_grid", texrepeat=[1.0, 1.0], texuniform=True)
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "world_floor_grid"
        centre = (lo + hi) / 2
        spec.worldbody.add_light(name="sun", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                                 pos=[float(centre[0]), float(centre[1]), 5.0], dir=[0.3, 0.2, -1.0],
                                 diffuse=[0.5, 0.5, 0.5], castshadow=False)
        for uid, inst in self.instances.items():
            for part in inst.parts:
                _add_part(spec, uid, inst.category, part)
        if free_camera:
            add_free_camera(spec)

    def build(self, free_camera: bool = True) -> mujoco.MjModel:
        """The compiled model, for camera-only use."""
        return self.to_spec(free_camera).compile()

    def label_table(self, model: mujoco.MjModel) -> LabelTable:
        """Map the geoms of a compiled model (this world, possibly with a robot attached) to uids."""
        geom_uid = np.zeros(model.ngeom, dtype=np.int32)
        for g in range(model.ngeom):
            m = _NAME.search(model.geom(g).name)
            if m and int(m.group(1)) in self.instances:
                geom_uid[g] = int(m.group(1))
        return LabelTable(geom_uid, self.labels)
