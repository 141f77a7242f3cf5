"""The manifest of a policy directory: the SHA-256 of every file, and the check that loads them.

``manifest.json``::

    {"format": "quadctl-policy", "version": 1,
     "files": {"env.json": "<64 hex digits>", "network.json": "...", ...}}

It lists every file of the (flat) directory but itself. :func:`read_verified` reads each listed
file once, checks its digest and returns the bytes it checked, so what is parsed afterwards is
exactly what was verified (nothing is read from disk a second time). It refuses, with a
:class:`~quadctl.policy_format.errors.ManifestError` naming the file: a missing, empty or
malformed manifest, a listed file that is missing or whose digest differs, and any entry of the
directory that is not listed (a stray file, a subdirectory, a link).

The digests detect a damaged or partly replaced directory. They do not authenticate it: whoever
can write the files can rewrite the manifest. What makes the format safe to load is that nothing
in it is code (JSON, safetensors, ONNX), not the manifest.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable
from pathlib import Path

from quadctl.policy_format.errors import ManifestError, PolicyFormatError
from quadctl.policy_format.strict_json import dumps, loads_strict, object_with

MANIFEST_FILE = "manifest.json"
#: ``format`` and ``version`` of the manifest this code reads and writes.
FORMAT_NAME = "quadctl-policy"
FORMAT_VERSION = 1

_DIGEST = re.compile(r"[0-9a-f]{64}")
#: File names a manifest may list: plain names in the directory, no paths.
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")


def sha256_bytes(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def _check_name(name: object, manifest: Path) -> str:
    if not isinstance(name, str) or not _NAME.fullmatch(name) or name == MANIFEST_FILE:
        raise ManifestError(
            manifest, f"lists {name!r}; allowed: plain file names of the directory (no paths), not {MANIFEST_FILE}"
        )
    return name


def manifest_bytes(files: dict[str, bytes]) -> bytes:
    """The ``manifest.json`` of a directory holding ``files`` (name -> content)."""
    if not files:
        raise ManifestError(MANIFEST_FILE, "would list no files; a policy directory holds at least one")
    for name in files:
        _check_name(name, Path(MANIFEST_FILE))
    digests = {name: sha256_bytes(files[name]) for name in sorted(files)}
    return dumps({"format": FORMAT_NAME, "version": FORMAT_VERSION, "files": digests})


def write_directory(directory: Path, files: dict[str, bytes]) -> Path:
    """Write ``files`` (name -> content) and their manifest into the existing, empty ``directory``."""
    directory = Path(directory)
    manifest = manifest_bytes(files)
    for name, data in files.items():
        (directory / name).write_bytes(data)
    (directory / MANIFEST_FILE).write_bytes(manifest)
    return directory


def read_manifest(directory: Path) -> dict[str, str]:
    """The ``files`` mapping (name -> hex SHA-256) of ``directory``'s manifest, checked for form."""
    path = Path(directory) / MANIFEST_FILE
    if not Path(directory).is_dir():
        raise ManifestError(directory, "no such policy directory; allowed: a directory holding manifest.json")
    if path.is_symlink() or not path.is_file():
        raise ManifestError(path, "missing: a policy directory must hold manifest.json (a regular file)")
    try:
        value = object_with(loads_strict(path.read_bytes(), path), path, ("format", "version", "files"))
    except PolicyFormatError as exc:
        raise ManifestError(path, exc.problem) from exc
    if value["format"] != FORMAT_NAME or value["version"] != FORMAT_VERSION:
        raise ManifestError(
            path,
            f"format {value['format']!r} version {value['version']!r}; this code reads {FORMAT_NAME!r} "
            f"version {FORMAT_VERSION}",
        )
    files = value["files"]
    if not isinstance(files, dict) or not files:
        raise ManifestError(path, "lists no files: an empty manifest verifies nothing, so it is refused")
    for name, digest in files.items():
        _check_name(name, path)
        if not isinstance(digest, str) or not _DIGEST.fullmatch(digest):
            raise ManifestError(path, f"digest of {name!r} is {digest!r}; allowed: 64 lower-case hex digits (SHA-256)")
    return dict(files)


def read_verified(directory: Path, required: Iterable[str] = ()) -> dict[str, bytes]:
    """The content of every file ``directory``'s manifest lists, each checked against its digest.

    Args:
        directory: a policy directory.
        required: names the manifest must list (the format's files).

    Raises:
        ManifestError: naming the file, for a missing/empty/malformed manifest, a required file
            not listed, a listed file missing or altered, or an entry of the directory not listed.
    """
    directory = Path(directory)
    listed = read_manifest(directory)
    manifest = directory / MANIFEST_FILE
    for name in required:
        if name not in listed:
            raise ManifestError(directory / name, f"not listed in {manifest}; the format requires it")
    for entry in sorted(directory.iterdir()):
        if entry.name == MANIFEST_FILE:
            continue
        if entry.name not in listed:
            raise ManifestError(entry, f"not listed in {manifest}: a policy directory holds only the files it lists")
        if entry.is_symlink() or not entry.is_file():
            raise ManifestError(entry, "not a regular file; a policy directory holds only regular files")
    out: dict[str, bytes] = {}
    for name, digest in listed.items():
        path = directory / name
        if not path.is_file():
            raise ManifestError(
                path, f"missing: listed in {manifest}; allowed: a policy directory with every file it lists"
            )
        data = path.read_bytes()
        if sha256_bytes(data) != digest:
            raise ManifestError(
                path, f"altered: its SHA-256 differs from the one {manifest} records; allowed: the file as written"
            )
        out[name] = data
    return out
