"""Running independent jobs (training seeds, evaluation rows, checkpoints) locally or on Ray.

An :class:`Executor` maps a module-level function over picklable jobs. :class:`LocalExecutor`
runs them one after the other in this process; :class:`ProcessExecutor` on a pool of worker
processes of this machine (the standard library's, no extra needed); :class:`RayExecutor` submits
each as a Ray task, to a local Ray instance or to any Ray cluster (``address``). Ray is an optional extra
(``pip install quadctl[ray]``): nothing here imports it until a :class:`RayExecutor` is made.

Jobs carry their data (configurations as dictionaries, policy files as bytes), not paths, and a
job's result comes back the same way, so a task may run on a machine that does not share this
one's file system.
"""

from __future__ import annotations

import io
import os
import tarfile
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Protocol, TypeVar

from quadctl.errors import ConfigError, QuadctlError

T = TypeVar("T")
R = TypeVar("R")

#: Object store of a local Ray instance [bytes]: small, this is a 2-core, 24 GiB machine.
LOCAL_OBJECT_STORE_BYTES = 256 * 1024**2


class RayUnavailableError(QuadctlError):
    """Ray is not installed (``pip install quadctl[ray]``)."""


class Executor(Protocol):
    """Maps a function over jobs; results in job order."""

    def map(self, fn: Callable[[T], R], jobs: Sequence[T], cpus_per_job: int = 1) -> list[R]: ...


class LocalExecutor:
    """Runs each job in this process, in order."""

    def map(self, fn: Callable[[T], R], jobs: Sequence[T], cpus_per_job: int = 1) -> list[R]:
        return [fn(job) for job in jobs]


class ProcessExecutor:
    """Runs the jobs on ``workers`` processes of this machine (started with ``spawn``: a fresh
    interpreter each, so no thread pool or MuJoCo state of this process is copied), kept for the
    executor's life. Results in job order, the same as :class:`LocalExecutor`'s: every job is
    deterministic in its data."""

    def __init__(self, workers: int) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ConfigError("ProcessExecutor", "workers", workers, "an integer >= 1")
        self.workers = workers
        self._pool = None

    def map(self, fn: Callable[[T], R], jobs: Sequence[T], cpus_per_job: int = 1) -> list[R]:
        if self._pool is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))
        return list(self._pool.map(fn, jobs))

    def shutdown(self) -> None:
        """Stop the worker processes."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class RayExecutor:
    """Runs each job as a Ray task.

    Args:
        address: a Ray cluster's address (``"ray://host:10001"``, ``"auto"``, ...); None starts a
            local instance with ``num_cpus`` CPUs (every CPU of this machine by default).
        num_cpus: CPUs of the local instance.
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None) -> None:
        try:
            import ray
        except ImportError as exc:
            raise RayUnavailableError("Ray is not installed: pip install quadctl[ray]") from exc
        self._ray = ray
        if not ray.is_initialized():
            if address is None:
                ray.init(
                    num_cpus=num_cpus or os.cpu_count() or 1,
                    object_store_memory=LOCAL_OBJECT_STORE_BYTES,
                    include_dashboard=False,
                    logging_level="warning",
                )
            else:
                ray.init(address=address, logging_level="warning")

    def map(self, fn: Callable[[T], R], jobs: Sequence[T], cpus_per_job: int = 1) -> list[R]:
        task = self._ray.remote(num_cpus=cpus_per_job)(fn)
        return self._ray.get([task.remote(job) for job in jobs])

    def shutdown(self) -> None:
        """Disconnect (and stop a local instance)."""
        self._ray.shutdown()


def make_executor(ray: str | None, workers: int = 1) -> LocalExecutor | ProcessExecutor | RayExecutor:
    """The executor of a command line's ``--ray`` and ``--workers`` values: ``ray`` None (not
    given) runs locally, in this process (``workers`` 1) or on ``workers`` processes; ``"local"``
    starts a local Ray instance, anything else is a Ray cluster address (``workers`` must be 1:
    Ray places the jobs)."""
    if ray is None:
        return LocalExecutor() if workers == 1 else ProcessExecutor(workers)
    if not isinstance(ray, str) or not ray:
        raise ConfigError("make_executor", "ray", ray, "None, 'local' or a Ray address")
    if workers != 1:
        raise ConfigError("make_executor", "workers", workers, "1 with Ray (Ray places the jobs on its CPUs)")
    return RayExecutor(None if ray == "local" else ray)


def pack_directory(directory: Path, skip: Iterable[str] = ()) -> bytes:
    """A directory's files as a gzip'd tar (names relative to it), ``skip`` naming top-level
    entries to leave out."""
    directory = Path(directory)
    skipped = set(skip)
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for path in sorted(directory.iterdir()):
            if path.name not in skipped:
                tar.add(path, arcname=path.name)
    return buf.getvalue()


def unpack_directory(data: bytes, directory: Path) -> Path:
    """Extract :func:`pack_directory`'s bytes into ``directory`` (created), refusing any member
    that is not a plain file or directory inside it."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        tar.extractall(directory, filter="data")
    return directory


def files_as_bytes(paths: dict[str, Path]) -> dict[str, bytes]:
    """``{name: file content}`` for shipping files with a job."""
    return {name: Path(p).read_bytes() for name, p in paths.items()}


def write_files(files: dict[str, bytes], directory: Path) -> Path:
    """Write :func:`files_as_bytes`' dictionary into ``directory`` (plain names only)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        if Path(name).name != name:
            raise ConfigError("write_files", "name", name, "a plain file name")
        (directory / name).write_bytes(data)
    return directory
