"""The actor network of a policy: its layout (``network.json``) and weights (``weights.safetensors``).

The network is stable-baselines3's ``MlpPolicy`` actor: the observation, flattened, through
``len(net_arch)`` Linear layers each followed by the activation, then one Linear layer to the
action mean. The deterministic action is that mean, clipped to ``[action_low, action_high]``.

``network.json``::

    {"observation_dim": 69, "action_dim": 16, "net_arch": [128, 128], "activation": "tanh",
     "action_low": [-1.0, ...], "action_high": [1.0, ...]}

``weights.safetensors`` holds float32 tensors under stable-baselines3's own state-dict names
(:meth:`NetworkLayout.tensor_shapes`), so the mapping from an SB3 model is the identity:
``mlp_extractor.policy_net.<2i>.weight`` (out, in) and ``.bias`` (out,) for hidden layer ``i``,
``action_net.weight`` (action_dim, last) and ``action_net.bias`` (action_dim,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadctl.policy_format.errors import PolicyFormatError
from quadctl.policy_format.strict_json import dumps, loads_strict, object_with
from quadctl.validation import is_number

NETWORK_FILE = "network.json"
WEIGHTS_FILE = "weights.safetensors"
#: Activations the format knows (stable-baselines3's ``activation_fn`` names, lower case).
ACTIVATIONS: tuple[str, ...] = ("tanh", "relu")
_KEYS = ("observation_dim", "action_dim", "net_arch", "activation", "action_low", "action_high")


def _positive_int(value: Any, what: str, path: Path | str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise PolicyFormatError(path, f"{what} = {value!r}; allowed: an integer >= 1")
    return value


@dataclass(frozen=True)
class NetworkLayout:
    """Shape of the actor network.

    Attributes:
        observation_dim: length of the observation.
        action_dim: length of the action.
        net_arch: widths of the hidden layers.
        activation: one of :data:`ACTIVATIONS`.
        action_low, action_high: (action_dim,) bounds the action is clipped to.
    """

    observation_dim: int
    action_dim: int
    net_arch: tuple[int, ...]
    activation: str
    action_low: tuple[float, ...]
    action_high: tuple[float, ...]

    def __post_init__(self) -> None:
        path = NETWORK_FILE
        _positive_int(self.observation_dim, "observation_dim", path)
        _positive_int(self.action_dim, "action_dim", path)
        if not isinstance(self.net_arch, (list, tuple)):
            raise PolicyFormatError(path, f"net_arch = {self.net_arch!r}; allowed: a list of integers >= 1")
        object.__setattr__(self, "net_arch", tuple(_positive_int(w, "net_arch width", path) for w in self.net_arch))
        if not isinstance(self.activation, str) or self.activation not in ACTIVATIONS:
            raise PolicyFormatError(path, f"activation {self.activation!r}; allowed: {list(ACTIVATIONS)}")
        for name in ("action_low", "action_high"):
            values = getattr(self, name)
            ok = isinstance(values, (list, tuple)) and len(values) == self.action_dim
            if not (ok and all(is_number(v) and math.isfinite(v) for v in values)):
                raise PolicyFormatError(path, f"{name} = {values!r}; allowed: {self.action_dim} finite numbers")
            object.__setattr__(self, name, tuple(float(v) for v in values))
        if any(lo > hi for lo, hi in zip(self.action_low, self.action_high, strict=True)):
            raise PolicyFormatError(path, "action_low must not exceed action_high")

    def tensor_shapes(self) -> dict[str, tuple[int, ...]]:
        """Name -> shape of every tensor ``weights.safetensors`` must hold (and no other)."""
        shapes: dict[str, tuple[int, ...]] = {}
        last = self.observation_dim
        for i, width in enumerate(self.net_arch):
            shapes[f"mlp_extractor.policy_net.{2 * i}.weight"] = (width, last)
            shapes[f"mlp_extractor.policy_net.{2 * i}.bias"] = (width,)
            last = width
        shapes["action_net.weight"] = (self.action_dim, last)
        shapes["action_net.bias"] = (self.action_dim,)
        return shapes

    def to_json(self) -> bytes:
        """The content of ``network.json``."""
        return dumps(
            {
                "observation_dim": self.observation_dim,
                "action_dim": self.action_dim,
                "net_arch": list(self.net_arch),
                "activation": self.activation,
                "action_low": list(self.action_low),
                "action_high": list(self.action_high),
            }
        )

    @classmethod
    def from_json(cls, data: bytes, path: Path | str = NETWORK_FILE) -> NetworkLayout:
        """Read ``network.json`` (its bytes; ``path`` names it in errors)."""
        value = object_with(loads_strict(data, path), path, _KEYS)
        for key in ("net_arch", "action_low", "action_high"):
            v = value[key]
            if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                raise PolicyFormatError(path, f"{key} must be a list of numbers")
        try:
            return cls(
                value["observation_dim"], value["action_dim"], tuple(value["net_arch"]), value["activation"],
                tuple(value["action_low"]), tuple(value["action_high"]),
            )  # fmt: skip
        except PolicyFormatError as exc:
            raise PolicyFormatError(path, exc.problem) from exc


def weights_to_bytes(weights: dict[str, np.ndarray], layout: NetworkLayout) -> bytes:
    """The content of ``weights.safetensors`` (checked against ``layout`` first)."""
    from safetensors.numpy import save

    check_weights(weights, layout, WEIGHTS_FILE)
    return save({k: np.ascontiguousarray(weights[k], dtype=np.float32) for k in sorted(weights)})


def weights_from_bytes(data: bytes, layout: NetworkLayout, path: Path | str = WEIGHTS_FILE) -> dict[str, np.ndarray]:
    """Read ``weights.safetensors`` (its bytes): float32 arrays, checked against ``layout``.

    safetensors is a JSON header and raw little-endian numbers: reading it runs no code."""
    from safetensors import SafetensorError
    from safetensors.numpy import load

    try:
        weights = load(data)
    except (SafetensorError, ValueError, TypeError, OverflowError) as exc:
        raise PolicyFormatError(path, f"not a safetensors file ({exc}); allowed: the weights as written") from exc
    check_weights(weights, layout, path)
    return weights


def check_weights(weights: dict[str, np.ndarray], layout: NetworkLayout, path: Path | str) -> None:
    """:class:`PolicyFormatError` unless ``weights`` holds exactly the layout's tensors, float32,
    of their shapes, finite."""
    expected = layout.tensor_shapes()
    missing = sorted(set(expected) - set(weights))
    extra = sorted(set(weights) - set(expected))
    if missing or extra:
        raise PolicyFormatError(path, f"tensors missing {missing}, unknown {extra}; expected {sorted(expected)}")
    for name, shape in expected.items():
        w = weights[name]
        if not isinstance(w, np.ndarray) or w.dtype != np.float32 or w.shape != shape:
            got = (getattr(w, "dtype", type(w).__name__), getattr(w, "shape", None))
            raise PolicyFormatError(path, f"tensor {name} is {got}; expected float32 {shape}")
        if not np.isfinite(w).all():
            raise PolicyFormatError(path, f"tensor {name} holds NaN or infinite values")
