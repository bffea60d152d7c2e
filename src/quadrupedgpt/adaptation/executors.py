"""Executors: run many independent simulations in parallel behind one interface.

``make_executor(ExecutorConfig(name="local"|"ray", workers=N))`` builds one from the registry
:data:`EXECUTORS`. ``map(fn, jobs, progress)`` returns ``[fn(job) for job in jobs]`` in job order;
``fn`` must be a picklable top-level function. ``local`` is a process pool (``workers=1`` runs in this
process, with no pool); ``ray`` submits Ray tasks to the cluster at ``ray_address`` or, when that is
unset, at ``$RAY_ADDRESS`` (``ray start --head`` prints it; ``auto`` finds a cluster started on this
machine), or to a private local Ray instance with ``workers`` CPUs when neither is given.

On a cluster, this package's own code travels with the tasks (Ray ``runtime_env`` ``py_modules``), so
the workers run exactly the driver's version of it; its dependencies (mujoco, proxsuite, numpy, ...)
must be installed on every node (``pip install quadrupedgpt`` there, or an image that has them).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from quadrupedgpt.adaptation.errors import ExecutorError
from quadrupedgpt.robot.processes import simulation_pool

J = TypeVar("J")
R = TypeVar("R")
Progress = Callable[[int], None]   # called with the number of jobs just finished


@dataclass(frozen=True)
class ExecutorConfig:
    name: str = "local"
    workers: int = 0                  # 0: every CPU of this machine
    ray_address: str | None = None    # e.g. "auto" or "ray://head:10001"; None: $RAY_ADDRESS, else local
    ship_package: bool = True         # send this package's code to a cluster's workers (runtime_env)

    def __post_init__(self) -> None:
        if self.name not in EXECUTORS:
            raise ExecutorError(f"unknown executor {self.name!r}; allowed: {', '.join(EXECUTORS)}")
        if self.workers < 0:
            raise ExecutorError(f"workers must be >= 0 (0: all CPUs), got {self.workers}")

    @property
    def n_workers(self) -> int:
        return self.workers or os.cpu_count() or 1


class Executor(Protocol):
    name: str

    def map(self, fn: Callable[[J], R], jobs: Sequence[J], progress: Progress | None = None) -> list[R]:
        """``[fn(j) for j in jobs]``, computed in parallel, in job order."""
        ...

    def close(self) -> None:
        """Release workers (the executor can be used again afterwards)."""
        ...


class LocalExecutor:
    """A process pool on this machine, created on first use and kept for later calls."""

    name = "local"

    def __init__(self, config: ExecutorConfig) -> None:
        self.workers = config.n_workers
        self._pool: ProcessPoolExecutor | None = None

    def map(self, fn: Callable[[J], R], jobs: Sequence[J], progress: Progress | None = None) -> list[R]:
        if self.workers == 1 or len(jobs) <= 1:
            out = []
            for job in jobs:
                out.append(fn(job))
                if progress:
                    progress(1)
            return out
        if self._pool is None:
            self._pool = simulation_pool(self.workers)
        futures = {self._pool.submit(fn, job): i for i, job in enumerate(jobs)}
        results: list[Any] = [None] * len(jobs)
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                results[futures[f]] = f.result()
            if progress:
                progress(len(done))
        return results

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class RayExecutor:
    """Ray tasks (one CPU each); starts or joins Ray on first use."""

    name = "ray"

    def __init__(self, config: ExecutorConfig) -> None:
        self.config = config
        self._ray: Any = None
        self._started = False
        self._remote: dict[Callable[..., Any], Any] = {}

    def _init(self) -> Any:
        if self._ray is None:
            try:
                self._ray = importlib.import_module("ray")
            except ImportError:
                raise ExecutorError("the ray executor needs Ray: pip install 'quadrupedgpt[ray]'") from None
        if not self._ray.is_initialized():
            address = self.config.ray_address or os.environ.get("RAY_ADDRESS") or None
            kwargs: dict[str, Any] = {"address": address, "log_to_driver": False}
            if address is None:                 # a private local instance: we size it
                kwargs.update(num_cpus=self.config.n_workers, include_dashboard=False)
            elif self.config.ship_package:      # a cluster: its workers get this package's code
                kwargs["runtime_env"] = package_runtime_env()
            try:
                self._ray.init(**kwargs)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                raise ExecutorError(f"cannot join the Ray cluster at {address!r}: {str(exc)[:200]}") from None
            self._started = True
        return self._ray

    def map(self, fn: Callable[[J], R], jobs: Sequence[J], progress: Progress | None = None) -> list[R]:
        ray = self._init()
        if fn not in self._remote:
            self._remote[fn] = ray.remote(num_cpus=1)(fn)
        refs = [self._remote[fn].remote(job) for job in jobs]
        index = {ref: i for i, ref in enumerate(refs)}
        results: list[Any] = [None] * len(jobs)
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                results[index[ref]] = ray.get(ref)
            if progress:
                progress(len(done))
        return results

    def close(self) -> None:
        if self._ray is not None and self._started:
            self._ray.shutdown()
            self._started = False
        self._remote.clear()


def package_runtime_env() -> dict[str, Any]:
    """A Ray ``runtime_env`` that ships this package's source (``py_modules``) to the workers."""
    import quadrupedgpt

    return {"py_modules": [os.path.dirname(quadrupedgpt.__file__)],
            "excludes": ["__pycache__", "*.pyc"]}


EXECUTORS: dict[str, type] = {"local": LocalExecutor, "ray": RayExecutor}


def make_executor(config: ExecutorConfig | None = None) -> Executor:
    config = config or ExecutorConfig()
    return EXECUTORS[config.name](config)
