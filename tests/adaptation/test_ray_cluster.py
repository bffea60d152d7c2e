"""The Ray executor on a real multi-node cluster: ``ray start --head`` plus a worker node (two raylets on
this machine, one CPU each), joined through ``$RAY_ADDRESS`` alone, with this package's code shipped
in the runtime_env. It picks the same winner, with the same metrics bit for bit, as the local pool.

The fixture starts both nodes with ``--block`` in their own process groups and ends exactly those
groups (``ray stop`` would end every Ray process on the machine). Skipped, with the reason, where Ray
or its ``ray`` command is missing or the cluster does not come up within 90 s.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.executors import ExecutorConfig, make_executor
from quadrupedgpt.adaptation.lss import simulate_and_select
from quadrupedgpt.behavior import BehaviorParams

BASE = BehaviorParams(body_height_m=0.28, step_freq_hz=2.6, swing_height_m=0.09, stance_width_m=0.26)
CANDIDATES = [BASE.replace(swing_height_m=0.03, body_height_m=0.15), BASE, BASE.replace(step_freq_hz=3.4)]
CONFIG = LSSConfig(control_steps=30, selection_seeds=(0, 1), halving=None)
START_S = 90.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
    for p in procs:
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=10)


@pytest.fixture(scope="module")
def cluster():
    ray = pytest.importorskip("ray")
    ray_cmd = shutil.which("ray", path=str(Path(sys.executable).parent)) or shutil.which("ray")
    if ray_cmd is None:
        pytest.skip("the `ray` command is not installed beside this Python")
    port, temp = _free_port(), tempfile.mkdtemp(prefix="qgr", dir="/tmp")   # short: Ray's socket paths
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    common = ["--block", "--num-cpus=1", "--disable-usage-stats"]
    procs: list[subprocess.Popen] = []
    log = open(Path(temp) / "start.log", "w")       # noqa: SIM115 (closed at teardown)
    try:
        procs.append(subprocess.Popen([ray_cmd, "start", "--head", f"--port={port}", "--include-dashboard=false",
                                       f"--temp-dir={temp}", *common], env=env, stdout=log, stderr=log,
                                      start_new_session=True))
        address = f"127.0.0.1:{port}"
        deadline = time.monotonic() + START_S
        while time.monotonic() < deadline:
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            if procs[0].poll() is not None:
                break
            time.sleep(0.5)
        procs.append(subprocess.Popen([ray_cmd, "start", f"--address={address}", *common], env=env, stdout=log,
                                      stderr=log, start_new_session=True))
        ray.init(address=address, log_to_driver=False)
        while time.monotonic() < deadline and sum(n["Alive"] for n in ray.nodes()) < 2:
            time.sleep(0.5)
        nodes = sum(n["Alive"] for n in ray.nodes())
        ray.shutdown()
        if nodes < 2:
            pytest.skip(f"the two-node Ray cluster did not come up within {START_S:.0f} s ({nodes} node(s))")
        yield address
    except (OSError, ConnectionError, RuntimeError) as exc:
        pytest.skip(f"cannot start a local Ray cluster: {exc}")
    finally:
        if ray.is_initialized():
            ray.shutdown()
        _stop(procs)
        log.close()
        shutil.rmtree(temp, ignore_errors=True)


@pytest.mark.slow
def test_ray_cluster_via_ray_address_matches_the_local_pool(cluster, monkeypatch):
    import ray

    local = make_executor(ExecutorConfig("local", workers=2))
    try:
        expected = simulate_and_select("upward_stairs", CANDIDATES, local, CONFIG)
    finally:
        local.close()
    monkeypatch.setenv("RAY_ADDRESS", cluster)       # the address alone: no --ray-address
    ex = make_executor(ExecutorConfig("ray"))
    try:
        got = simulate_and_select("upward_stairs", CANDIDATES, ex, CONFIG)
        assert sum(n["Alive"] for n in ray.nodes()) == 2
        assert ray.cluster_resources()["CPU"] == 2.0
        assert ray.get_runtime_context().runtime_env.get("py_modules")      # the package was shipped
    finally:
        ex.close()
    assert got.winner == expected.winner
    for a, b in zip(got.rungs[0].scores, expected.rungs[0].scores):
        assert a.metrics == b.metrics
