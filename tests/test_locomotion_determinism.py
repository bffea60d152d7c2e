"""Episodes repeat bit for bit from a seed: the MPC's QP solver is proxsuite's generic build (its AVX
builds return answers that differ at 1e-12 between solves of the same QP, which walking amplifies)."""

import subprocess
import sys

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.qp import BUILD


def test_the_generic_build_is_loaded():
    assert BUILD == "proxsuite_pywrap"


def test_importing_proxsuite_first_is_reported():
    code = ("import logging; logging.basicConfig(); import proxsuite; import quadrupedgpt.locomotion.qp as q; "
            "print(q.BUILD)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    build = out.stdout.strip()
    # on a CPU without AVX2 proxsuite's own choice is the generic build and there is nothing to report
    assert (build == "proxsuite_pywrap") or ("Import quadrupedgpt first" in out.stderr and build in out.stderr)


def test_the_same_seed_gives_the_same_episode_whatever_ran_before():
    # uneven ground, Fixed parameters, seed 1006: with the AVX-512 build the same episode run twice
    # parted within its first 250 control steps
    params = BehaviorParams.midpoint()
    first = run_episode("uneven_ground", params, 1006, EpisodeConfig())
    run_episode("upward_stairs", params, 3, EpisodeConfig(control_steps=50))
    again = run_episode("uneven_ground", params, 1006, EpisodeConfig())
    assert first.steps == again.steps == 250
    assert np.array_equal(first.per_step, again.per_step) and first.metrics == again.metrics
