"""Trained policies for evaluation: the deterministic action behind its observation
normalisation, and the environment configuration the policy was trained in.

By default a policy is loaded from the pickle-free format (:mod:`quadctl.policy_format`): a
``policy/`` directory of plain data (safetensors weights, JSON), verified against its manifest.
Training runs write one beside SB3's files (``runs/<name>/policy/``, and in every checkpoint),
and so do ``training/select_checkpoint.py --export`` and ``training/export.py --from-sb3``.

stable-baselines3's own files (``final_model.zip``, ``vec_normalize.pkl``) are pickles: loading
one executes whatever code the file holds. They are loaded only when the caller says it trusts
them (``trust=True``; the scripts' ``--trust-pickle``), otherwise
:class:`~quadctl.policy_format.UntrustedPickleError` says why. :class:`LoadedPolicy` is that
trusted SB3 load (SB3's own ``predict``, the reference the safe format is tested against);
constructing it directly is itself the opt-in.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from quadctl.envs.config import EnvConfig
from quadctl.errors import CheckpointError, ConfigFileError, UsageError
from quadctl.fileio import sha256_file
from quadctl.policy_format import (
    NETWORK_FILE,
    POLICY_DIR,
    Normalization,
    PolicyData,
    PolicyFormatError,
    UntrustedPickleError,
    is_policy_dir,
    read_policy_dir,
    write_policy_dir,
)
from quadctl.training.checkpoints import load_model
from quadctl.training.config import TrainConfig
from quadctl.validation import read_yaml_file

MODEL_FILE = "final_model.zip"
NORMALIZE_FILE = "vec_normalize.pkl"
CONFIG_FILE = "config.yaml"

#: Why pickles need an explicit opt-in (the error's explanation).
PICKLE_RISK = (
    "stable-baselines3 files are pickles, and unpickling a file executes whatever code it holds; "
    "load the pickle-free policy/ directory instead (training runs write it; training/export.py "
    "--from-sb3 DIR --trust-pickle converts SB3 files you made), or pass trust=True (--trust-pickle) "
    "for files you made yourself"
)


class LoadedPolicy:
    """A trained policy from stable-baselines3's files (unpickles both: only files you trust):
    observation normalisation from its VecNormalize statistics, then SB3's deterministic
    ``predict``.

    Args:
        model_path: ``final_model.zip`` (or a checkpoint's ``model.zip``).
        normalize_path: its ``vec_normalize.pkl``.
    """

    def __init__(self, model_path: Path, normalize_path: Path) -> None:
        self.model = load_model(model_path)
        normalize_path = Path(normalize_path)
        if not normalize_path.is_file():
            raise CheckpointError(normalize_path, "VecNormalize statistics file is missing")
        try:
            with open(normalize_path, "rb") as fh:
                vn = pickle.load(fh)
        except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError) as exc:
            raise CheckpointError(normalize_path, f"cannot be read ({type(exc).__name__}: {exc})") from exc
        #: The unpickled VecNormalize (its statistics; no environment attached).
        self.vec_normalize = vn
        self.obs_rms = vn.obs_rms
        self.clip_obs = float(vn.clip_obs)
        self.epsilon = float(vn.epsilon)
        n_obs = self.model.observation_space.shape[0]
        if self.obs_rms.mean.shape != (n_obs,):
            raise CheckpointError(
                normalize_path,
                f"statistics of shape {self.obs_rms.mean.shape}; the model {Path(model_path).name} expects ({n_obs},)",
            )
        try:  # the checks of the safe format: finite means, finite variances >= 0, clip and epsilon > 0
            Normalization(np.asarray(vn.obs_rms.mean), np.asarray(vn.obs_rms.var), self.clip_obs, self.epsilon)
        except PolicyFormatError as exc:
            raise CheckpointError(normalize_path, exc.problem) from exc
        self.action_dim = int(self.model.action_space.shape[0])
        self.observation_dim = int(n_obs)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        norm = np.clip(
            (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
            -self.clip_obs,
            self.clip_obs,
        )
        action, _ = self.model.predict(norm.astype(np.float32), deterministic=True)
        return action


class TrainedPolicy(NamedTuple):
    """A policy with the environment it was trained in.

    Attributes:
        policy: the callable observation (observation_dim,) -> action (action_dim,) float32: a
            :class:`~quadctl.policy_format.TorchPolicy` (safe format) or a :class:`LoadedPolicy`
            (trusted SB3 pickles); both give bitwise the same actions.
        env: the training environment's configuration (rebuild evaluation environments from it,
            e.g. with :meth:`EnvConfig.for_trials`).
        directory: where it was loaded from (the ``policy/`` directory, or the SB3 files' one).
        data: the policy in the safe format (as read, or converted in memory from the pickles);
            what evaluation jobs carry to their workers.
        source: ``"safe"`` or ``"sb3-pickle"``.
    """

    policy: Callable[[np.ndarray], np.ndarray]
    env: EnvConfig
    directory: Path
    data: PolicyData
    source: str


def read_run_config(directory: Path) -> TrainConfig:
    """The :class:`TrainConfig` stored in a run or policy directory (``config.yaml``).

    Raises:
        CheckpointError: naming the directory or the file: no such directory, no ``config.yaml``,
            or one that is not YAML (binary, a syntax error, Python tags).
        ConfigError: a ``config.yaml`` whose fields are not a valid :class:`TrainConfig`.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise CheckpointError(directory, "no such run or policy directory; allowed: a directory a training run wrote")
    path = directory / CONFIG_FILE
    if not path.is_file():
        raise CheckpointError(
            path,
            "missing: the training configuration is needed to rebuild the environment; allowed: a directory "
            "train_ppo.py or distill.py wrote (a run, or a policy exported from one), which holds it",
        )
    try:
        data = read_yaml_file(path, "a YAML mapping of TrainConfig fields (the run's resolved configuration)")
    except ConfigFileError as exc:
        raise CheckpointError(path, f"cannot be read as YAML ({exc.problem})") from exc
    return TrainConfig.from_dict(data)


def check_sizes(env: EnvConfig, env_file: Path, observation_dim: int, action_dim: int, policy_file: Path) -> None:
    """:class:`CheckpointError` naming ``env_file`` and both sizes unless the environment (read from
    ``env_file``) has the policy's observation and action lengths (read from ``policy_file``)."""
    if (observation_dim, action_dim) != (env.observation_dim, env.action_dim):
        raise CheckpointError(
            env_file,
            f"its environment has observation {env.observation_dim}, action {env.action_dim} ({env.action} action, "
            f"{env.observation} observation), but {policy_file} has observation {observation_dim}, action "
            f"{action_dim}; allowed: the environment the policy was trained in",
        )


def check_policy_env(data: PolicyData, env: EnvConfig, env_file: Path, policy_dir: Path) -> None:
    """:func:`check_sizes` for a policy directory's network against an environment."""
    check_sizes(env, env_file, data.layout.observation_dim, data.layout.action_dim, Path(policy_dir) / NETWORK_FILE)


def safe_policy_dir(path: Path) -> Path | None:
    """The policy directory of ``path``: ``path`` itself when it holds a manifest, else
    ``path/policy`` when that does; None when neither does."""
    path = Path(path)
    if is_policy_dir(path):
        return path
    if is_policy_dir(path / POLICY_DIR):
        return path / POLICY_DIR
    return None


def _sb3_files(path: Path, model_file: str, normalize_path: Path | None) -> tuple[Path, Path, Path]:
    """(model zip, VecNormalize pickle, directory of config.yaml) of an SB3 policy at ``path``."""
    model_path = path / model_file if path.is_dir() else path
    directory = model_path.parent
    config_dir = directory
    if not (directory / CONFIG_FILE).is_file() and (directory.parent.parent / CONFIG_FILE).is_file():
        config_dir = directory.parent.parent  # runs/<name>/checkpoints/step_N/model.zip
    normalize = Path(normalize_path) if normalize_path is not None else directory / NORMALIZE_FILE
    return model_path, normalize, config_dir


def _load_sb3(model_path: Path, normalize: Path, config_dir: Path) -> tuple[LoadedPolicy, PolicyData]:
    """The trusted SB3 load and the same policy in the safe format (in memory)."""
    from quadctl.policy_format.sb3 import policy_data_from_sb3, source_versions

    config = read_run_config(config_dir)
    policy = LoadedPolicy(model_path, normalize)
    check_sizes(config.env, config_dir / CONFIG_FILE, policy.observation_dim, policy.action_dim, model_path)
    source: dict[str, Any] = {
        "converted_from": {
            "model": model_path.name,
            "model_sha256": sha256_file(model_path),
            "normalize": normalize.name,
            "normalize_sha256": sha256_file(normalize),
        },
        "num_timesteps": int(policy.model.num_timesteps),
        "versions": source_versions(),
    }
    data = policy_data_from_sb3(policy.model, policy.vec_normalize, config.env, source, name=str(model_path))
    return policy, data


def load_policy(
    path: Path, model_file: str = MODEL_FILE, normalize_path: Path | None = None, *, trust: bool = False
) -> TrainedPolicy:
    """Load a policy: the pickle-free format by default, SB3's pickles only with ``trust=True``.

    Args:
        path: a policy directory (holding ``manifest.json``), or a run / shipped-policy /
            checkpoint directory holding one as ``policy/``; or, for SB3's files, such a
            directory without one or the model zip itself (its directory must hold
            ``config.yaml``; a checkpoint's ``model.zip`` takes the run's from two levels up).
        model_file: the SB3 model's name inside a directory; naming another than
            ``final_model.zip`` asks for the SB3 files.
        normalize_path: SB3's VecNormalize statistics, if not beside the model; giving it asks
            for the SB3 files.
        trust: allow unpickling SB3's files (they execute code; only for files you made).

    Raises:
        UntrustedPickleError: the SB3 files would be loaded and ``trust`` is False.
        ManifestError, PolicyFormatError: a policy directory that does not verify or parse.
        CheckpointError: nothing loadable at ``path``.
    """
    path = Path(path)
    wants_sb3 = path.is_file() or normalize_path is not None or model_file != MODEL_FILE
    if not path.exists():
        raise CheckpointError(path, "no such policy file or directory")
    if not wants_sb3:
        safe = safe_policy_dir(path)
        if safe is not None:
            from quadctl.policy_format.actor import TorchPolicy

            data = read_policy_dir(safe)
            return TrainedPolicy(TorchPolicy(data), data.env, safe, data, "safe")
    model_path, normalize, config_dir = _sb3_files(path, model_file, normalize_path)
    if not model_path.is_file():
        raise CheckpointError(
            path, f"no policy: expected {POLICY_DIR}/manifest.json (the safe format) or {model_path.name}"
        )
    if not trust:
        raise UntrustedPickleError(model_path, f"refused without trust ({normalize.name} likewise): {PICKLE_RISK}")
    policy, data = _load_sb3(model_path, normalize, config_dir)
    return TrainedPolicy(policy, data.env, model_path.parent, data, "sb3-pickle")


def require_policy_kind(
    trained: TrainedPolicy, option: str, *, action: str, perceptive: bool | None = None
) -> TrainedPolicy:
    """``trained`` if its training environment has ``action`` (``"adaptive"`` or ``"residual"``)
    and, where ``perceptive`` is given, a height scan exactly when it is True; else a
    :class:`~quadctl.errors.UsageError` naming the option, the policy and what it should be, so
    that a policy is never reported under another kind's row label.
    """
    env = trained.env
    scan = env.height_scan is not None
    if env.action == action and (perceptive is None or scan == perceptive):
        return trained
    wanted = f"action {action!r}" + (
        "" if perceptive is None else (", a height scan" if perceptive else ", no height scan")
    )
    raise UsageError(
        f"{option} {trained.directory}: a policy trained with action {env.action!r}, "
        f"{'a' if scan else 'no'} height scan; allowed: a policy trained with {wanted}"
    )


def export_policy(
    path: Path,
    out_dir: Path,
    model_file: str = MODEL_FILE,
    normalize_path: Path | None = None,
    *,
    trust: bool = False,
) -> Path:
    """Convert SB3's files (a run's ``final_model.zip`` + ``vec_normalize.pkl``, or a checkpoint's
    ``model.zip`` + ``vec_normalize.pkl``) to a policy directory at ``out_dir``.

    This is the one direction that unpickles, so it requires ``trust=True`` (``--trust-pickle``):
    do it once, for files you made; afterwards load ``out_dir``. Arguments as :func:`load_policy`.
    Returns ``out_dir``.
    """
    path = Path(path)
    model_path, normalize, config_dir = _sb3_files(path, model_file, normalize_path)
    if not trust:
        raise UntrustedPickleError(
            model_path, f"export_policy unpickles it and {normalize.name}, so it needs trust=True: {PICKLE_RISK}"
        )
    if not model_path.is_file():
        raise CheckpointError(model_path, "model file is missing")
    _, data = _load_sb3(model_path, normalize, config_dir)
    return write_policy_dir(Path(out_dir), data)
