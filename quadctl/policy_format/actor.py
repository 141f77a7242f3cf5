"""The deterministic policy of a policy directory as a plain torch module, computing exactly what
stable-baselines3's ``model.predict(obs, deterministic=True)`` computes.

SB3's path for one observation: normalise in float64 (VecNormalize), cast to float32, reshape to
(1, n), flatten (``FlattenExtractor``), ``mlp_extractor.policy_net`` (Linear, activation, ...),
``action_net`` (Linear); the deterministic action of its diagonal Gaussian is the mean; then
``np.clip`` to the action space. :class:`TorchPolicy` runs the same torch operations on the same
float32 weights, so its actions are bitwise SB3's on the same CPU (``tests/test_policy_format.py``
checks it on observations recorded from rollouts).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from quadctl.policy_format.directory import PolicyData, read_policy_dir
from quadctl.policy_format.errors import ObservationShapeError, ObservationValueError
from quadctl.policy_format.network import NetworkLayout

_ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU}


class Actor(nn.Module):
    """SB3's actor: ``action_net(policy_net(flatten(obs)))``; parameter names are SB3's
    (``mlp_extractor.policy_net.*`` is stored without its ``mlp_extractor.`` prefix here)."""

    def __init__(self, layout: NetworkLayout) -> None:
        super().__init__()
        self.flatten = nn.Flatten()
        layers: list[nn.Module] = []
        last = layout.observation_dim
        for width in layout.net_arch:
            layers += [nn.Linear(last, width), _ACTIVATIONS[layout.activation]()]
            last = width
        self.policy_net = nn.Sequential(*layers)
        self.action_net = nn.Linear(last, layout.action_dim)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(batch, action_dim) action means of (batch, observation_dim) float32 observations."""
        return self.action_net(self.policy_net(self.flatten(obs)))


def build_actor(data: PolicyData) -> Actor:
    """An :class:`Actor` holding ``data``'s weights, in evaluation mode."""
    actor = Actor(data.layout)
    state = {}
    for name, w in data.weights.items():
        key = name.removeprefix("mlp_extractor.")
        state[key] = torch.from_numpy(np.array(w, dtype=np.float32))
    actor.load_state_dict(state, strict=True)
    actor.eval()
    return actor


class TorchPolicy:
    """Observation -> deterministic action of a policy directory, bitwise as SB3's ``predict``.

    Args:
        data: the policy directory's content (:func:`~quadctl.policy_format.read_policy_dir`).

    Attributes:
        data: that content (its ``env`` is the training environment).
        observation_dim, action_dim: sizes.
    """

    def __init__(self, data: PolicyData) -> None:
        self.data = data
        self.actor = build_actor(data)
        norm = data.normalization
        self._mean = norm.mean
        self._std = norm.std()
        self._clip = norm.clip
        self._low = np.array(data.layout.action_low, dtype=np.float32)
        self._high = np.array(data.layout.action_high, dtype=np.float32)
        self.observation_dim = data.layout.observation_dim
        self.action_dim = data.layout.action_dim

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """(..., n) normalised observation, float64, as VecNormalize computes it.

        Raises:
            ObservationShapeError: the last axis is not ``observation_dim`` long (an environment
                other than the one the policy was trained in).
        """
        if obs.shape[-1:] != self._mean.shape:
            raise ObservationShapeError(
                f"observation of shape {obs.shape}; this policy takes observations of length {self.observation_dim} "
                f"(its environment: {self.data.env.action} action, {self.data.env.observation} observation)"
            )
        return np.clip((obs - self._mean) / self._std, -self._clip, self._clip)

    def _checked(self, obs: np.ndarray, ndim: int, what: str) -> np.ndarray:
        obs = np.asarray(obs)
        if obs.ndim != ndim:
            shape = f"({self.observation_dim},)" if ndim == 1 else f"(batch, {self.observation_dim})"
            raise ObservationShapeError(f"observation of shape {obs.shape}; allowed for {what}: shape {shape}")
        flat = obs.reshape(-1).astype(float)
        if not np.isfinite(flat.dot(flat)):  # one product: NaN and inf propagate
            bad = np.flatnonzero(~np.isfinite(obs.reshape(-1)))
            raise ObservationValueError(
                f"observation with {bad.size} NaN or infinite entries (flat indices {bad[:8].tolist()}); "
                "allowed: finite numbers"
            )
        return obs

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """(action_dim,) float32 action of one (observation_dim,) raw observation.

        Raises:
            ObservationShapeError: not one observation of ``observation_dim``.
            ObservationValueError: NaN or infinite entries.
        """
        norm = self.normalize(self._checked(obs, 1, "a call")).astype(np.float32)
        with torch.no_grad():
            action = self.actor(torch.as_tensor(norm.reshape(1, self.observation_dim))).numpy()
        return np.clip(action.reshape(self.action_dim), self._low, self._high)

    def batch(self, obs: np.ndarray) -> np.ndarray:
        """(batch, action_dim) actions of (batch, observation_dim) observations, in one forward pass
        (float32 results may differ from one-at-a-time calls in the last bits: other kernels).

        Raises:
            ObservationShapeError: not a (batch, observation_dim) array.
            ObservationValueError: NaN or infinite entries.
        """
        norm = self.normalize(self._checked(obs, 2, "batch()")).astype(np.float32)
        with torch.no_grad():
            action = self.actor(torch.as_tensor(norm)).numpy()
        return np.clip(action, self._low, self._high)


def load_torch_policy(directory: Path) -> TorchPolicy:
    """The :class:`TorchPolicy` of a policy directory (verified against its manifest; no pickle)."""
    return TorchPolicy(read_policy_dir(directory))
