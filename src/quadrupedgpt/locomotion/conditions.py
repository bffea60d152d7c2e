"""The command-line options that say what a simulated episode's robot senses and is, and on which terrain
it walks; shared by ``walk``, ``bench locomotion``, ``lss`` and ``bench adaptation`` (``--ground`` and ``--state``
also by ``run`` and ``chat``).

``--ground perceived|truth|blind`` and ``--state estimated|truth`` (defaults: the elevation map from
the depth camera and the estimated state; the others are labelled ablations), ``--model own|menagerie``,
``--randomize`` (varied dynamics per episode, :class:`~quadrupedgpt.robot.dynamics.DynamicsRanges`);
``--terrain NAME`` or ``--terrain-json '{"kind": "stairs", ...}'`` (any terrain,
:func:`~quadrupedgpt.terrain.terrain_from_dict`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.estimation.senses import Ground, SensingConfig, StateSource
from quadrupedgpt.locomotion.episode import EpisodeConfig
from quadrupedgpt.robot.dynamics import DynamicsRanges
from quadrupedgpt.robot.variants import parse_model
from quadrupedgpt.terrain import TERRAIN_NAMES, Terrain, get_terrain, terrain_from_dict


def add_sensing_arguments(p: argparse.ArgumentParser, title: str = "what the robot senses"):
    """``--ground`` and ``--state`` in a group of their own (also ``run`` and ``chat``); returns the group."""
    g = p.add_argument_group(title)
    g.add_argument("--ground", choices=[m.value for m in Ground], default=Ground.PERCEIVED.value,
                   help="the controller's ground: the elevation map from the depth camera (default), the "
                        "terrain's own heights (ablation) or none")
    g.add_argument("--state", choices=[m.value for m in StateSource], default=StateSource.ESTIMATED.value,
                   help="the controller's base state: estimated from IMU, encoders and feet (default) or "
                        "the simulator's exact state (ablation)")
    return g


def sensing_from_args(args: argparse.Namespace) -> SensingConfig:
    """The :class:`SensingConfig` of ``--ground`` and ``--state``."""
    return dataclasses.replace(SensingConfig(), ground=args.ground, state=args.state)


def add_condition_arguments(p: argparse.ArgumentParser) -> None:
    g = add_sensing_arguments(p, "what the robot senses and is")
    g.add_argument("--model", default="own",
                   help="own: the project's Go2 model; menagerie: the official one ($MENAGERIE_ROOT); "
                        "a variant after a colon undoes a deviation (own:official-foot-solimp, "
                        "own:official-damping, own:timestep-5ms)")
    g.add_argument("--randomize", action="store_true",
                   help="vary the dynamics per episode: foot friction 0.4-1.0, payload 0-5 kg, motor "
                        "strength +-10 %%, control latency 0-20 ms, sensor noise 0.5-1.5x")


def add_terrain_arguments(p: argparse.ArgumentParser, default: str | None = "flat") -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--terrain", default=default, help=f"a benchmark terrain: {', '.join(TERRAIN_NAMES)}")
    g.add_argument("--terrain-json", metavar="JSON",
                   help='any terrain, e.g. \'{"kind": "stairs", "step_width_m": 0.3, "step_height_m": 0.15}\' '
                        "(kinds: flat, slope, stairs, uneven, boxes)")


def terrain_from_args(args: argparse.Namespace, seed: int = 0) -> Terrain:
    """The terrain of ``--terrain-json`` or ``--terrain`` (draw ``seed``); a clear error for bad JSON,
    unknown kinds or fields and out-of-range values."""
    if getattr(args, "terrain_json", None):
        try:
            spec = json.loads(args.terrain_json)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise TerrainError(f"--terrain-json is not valid JSON: {exc}") from None
        return terrain_from_dict(spec)
    if args.terrain is None:
        raise TerrainError(f"give --terrain (one of {', '.join(TERRAIN_NAMES)}) or --terrain-json")
    return get_terrain(args.terrain, seed=seed)


def episode_config(args: argparse.Namespace, **fields) -> EpisodeConfig:
    """An :class:`EpisodeConfig` with the options' sensing, model and randomisation, and ``fields``."""
    parse_model(args.model)
    return EpisodeConfig(sensing=sensing_from_args(args), model=args.model,
                         randomize=DynamicsRanges() if args.randomize else None, **fields)


def conditions_label(config: EpisodeConfig) -> str:
    """A short label of the non-default conditions for file names ('' for the defaults)."""
    c = config.conditions()
    parts = [f"ground-{c['ground']}" if c["ground"] != Ground.PERCEIVED.value else "",
             f"state-{c['state']}" if c["state"] != StateSource.ESTIMATED.value else "",
             "" if c["model"] == "own" else c["model"].replace(":", "-").replace(",", "-"),
             "randomized" if c["randomize"] else ""]
    return "_".join(p for p in parts if p)
