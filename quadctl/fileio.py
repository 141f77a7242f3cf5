"""Writing files so that an interrupted write never leaves a file that looks whole.

Every file quadctl writes (run records, checkpoints, gait files, evaluation JSON, exported
policies) goes through :func:`atomic_path` or :func:`atomic_directory`: the content is written
under a temporary ``.partial`` name beside the target and renamed onto it once complete, and
``os.replace`` is atomic on POSIX file systems. A crash leaves at most a ``.partial`` file or
directory, never a truncated target.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: Suffix of the temporary names (a ``step_X.partial`` directory is an incomplete checkpoint).
PARTIAL = ".partial"


def partial_name(path: Path) -> Path:
    """The temporary name of ``path``: ``<stem>.partial<suffix>``, so tools that insist on a suffix
    (stable-baselines3's ``save`` appends ``.zip`` to names without one) keep it."""
    return path.with_name(f"{path.stem}{PARTIAL}{path.suffix}")


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to; rename it onto ``path`` on success.

    On an exception the temporary file is removed and the target is left as it was. An OS error
    about the temporary file (a full disk, a target that is a directory) names the target, the
    path the caller gave, instead.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_name(target)
    try:
        yield tmp
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        if exc.errno is not None and exc.filename in (None, str(tmp), tmp):
            raise type(exc)(exc.errno, exc.strerror, str(target)) from exc
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


@contextmanager
def atomic_directory(path: str | Path) -> Iterator[Path]:
    """Yield an empty temporary directory; rename it onto ``path`` (replacing it) on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + PARTIAL)
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    try:
        yield tmp
        if target.exists():
            shutil.rmtree(target)
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically; returns the path."""
    return write_text_atomic(path, json.dumps(data, indent=2) + "\n")


def copy_atomic(source: str | Path, target: str | Path) -> Path:
    """Copy the file ``source`` to ``target`` atomically; returns the target."""
    with atomic_path(target) as tmp:
        shutil.copyfile(source, tmp)
    return Path(target)


def sha256_file(path: str | Path) -> str:
    """Hex SHA-256 digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()
