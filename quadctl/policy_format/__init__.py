"""A pickle-free format for trained policies: a directory whose files are plain data.

``<policy dir>/`` (written beside SB3's files as ``runs/<name>/policy/``,
``checkpoints/step_<N>/policy/`` and ``policies/<name>/policy/``):

=========================== ============================================================
file                        content
=========================== ============================================================
``manifest.json``           SHA-256 of every other file; loading refuses a missing,
                            altered or unlisted file and an empty manifest
``weights.safetensors``     actor weights (float32, SB3's state-dict names)
``network.json``            layout: observation/action sizes, net_arch, activation, action bounds
``normalization.json``      observation normalisation: mean, var, clip, epsilon
``env.json``                the EnvConfig the policy was trained in (``EnvConfig.to_dict()``)
``source.json``             optional: provenance (source files and SHA-256s, step, versions)
``policy.onnx``             optional: the policy as one ONNX graph (``training/export.py``)
=========================== ============================================================

Modules (one concept each): :mod:`.manifest` (digests and the verified read),
:mod:`.network`, :mod:`.normalization`, :mod:`.directory` (the directory as a whole),
:mod:`.actor` (the torch policy, bitwise SB3's ``predict``; imports torch), :mod:`.sb3` (from
SB3 objects), :mod:`.onnx_graph` (the ONNX graph; imports onnx), :mod:`.parity` (recorded
observations, action differences), :mod:`.errors`.

Importing this package imports neither torch nor stable-baselines3 (:mod:`quadctl.deploy`
relies on it); the names that need them load on first use.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from quadctl.policy_format.directory import (
    ENV_FILE,
    ONNX_FILE,
    OPTIONAL_FILES,
    POLICY_DIR,
    REQUIRED_FILES,
    SOURCE_FILE,
    PolicyData,
    is_policy_dir,
    policy_from_files,
    read_policy_dir,
    write_policy_dir,
)
from quadctl.policy_format.errors import (
    ManifestError,
    ObservationShapeError,
    ObservationValueError,
    PolicyFormatError,
    UntrustedPickleError,
)
from quadctl.policy_format.manifest import MANIFEST_FILE, read_manifest, read_verified
from quadctl.policy_format.network import NETWORK_FILE, WEIGHTS_FILE, NetworkLayout
from quadctl.policy_format.normalization import NORMALIZATION_FILE, Normalization

_LAZY: dict[str, str] = {
    "Actor": "quadctl.policy_format.actor",
    "TorchPolicy": "quadctl.policy_format.actor",
    "load_torch_policy": "quadctl.policy_format.actor",
    "policy_data_from_sb3": "quadctl.policy_format.sb3",
    "build_onnx": "quadctl.policy_format.onnx_graph",
    "record_observations": "quadctl.policy_format.parity",
    "action_differences": "quadctl.policy_format.parity",
}

__all__ = [
    "ENV_FILE",
    "MANIFEST_FILE",
    "NETWORK_FILE",
    "NORMALIZATION_FILE",
    "ONNX_FILE",
    "OPTIONAL_FILES",
    "POLICY_DIR",
    "REQUIRED_FILES",
    "SOURCE_FILE",
    "WEIGHTS_FILE",
    "Actor",
    "ManifestError",
    "NetworkLayout",
    "Normalization",
    "ObservationShapeError",
    "ObservationValueError",
    "PolicyData",
    "PolicyFormatError",
    "TorchPolicy",
    "UntrustedPickleError",
    "action_differences",
    "build_onnx",
    "is_policy_dir",
    "load_torch_policy",
    "policy_data_from_sb3",
    "policy_from_files",
    "read_manifest",
    "read_policy_dir",
    "read_verified",
    "record_observations",
    "write_policy_dir",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'quadctl.policy_format' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


if TYPE_CHECKING:  # pragma: no cover - for type checkers
    from quadctl.policy_format.actor import Actor, TorchPolicy, load_torch_policy
    from quadctl.policy_format.onnx_graph import build_onnx
    from quadctl.policy_format.parity import action_differences, record_observations
    from quadctl.policy_format.sb3 import policy_data_from_sb3
