"""PPO training machinery: configuration, environments, checkpoints, evaluation callbacks.

``training/train_ppo.py`` only wires these together. A run writes everything to its directory:

    runs/<name>/
        config.yaml          resolved configuration
        command.txt          the command line
        versions.json        Python, package and MuJoCo versions
        checkpoints/step_<N>/{model.zip, vec_normalize.pkl, meta.json}
        final_model.zip, vec_normalize.pkl
        learning_curve.csv, learning_curve.png
        tensorboard/
        timing.json          wall-clock time and environment steps

Checkpoints are written into ``step_<N>.partial/`` and renamed once complete; ``meta.json``
records the SHA-256 of each file, so a checkpoint whose files are missing or altered is reported
by :func:`load_checkpoint` as a :class:`~quadctl.errors.CheckpointError` naming the file.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import platform
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quadctl import paths
from quadctl.envs import AdaptiveGaitEnv, ResidualWalkEnv
from quadctl.envs.base import REWARD_SETS, QuadrupedWalkEnv
from quadctl.errors import CheckpointError, ConfigError, UnknownNameError, reject_unknown_fields
from quadctl.evaluation import RowSummary, TrialResult, run_trial
from quadctl.gait import GaitParams, resolve_gait
from quadctl.terrain import DEFAULT_LEVEL, LEVELS

CONFIG_DIR = paths.REPO_ROOT / "training" / "configs"
ENV_CLASSES: dict[str, type[QuadrupedWalkEnv]] = {"adaptive": AdaptiveGaitEnv, "residual": ResidualWalkEnv}
#: Terrain seeds at or above this are never used for training (held-out evaluation terrain).
HELD_OUT_SEED_START = 10_000


@dataclass(frozen=True)
class TrainConfig:
    """One training run (units: steps are environment steps summed over all environments).

    Attributes:
        env: ``"adaptive"`` (AdaptiveGaitEnv) or ``"residual"`` (ResidualWalkEnv).
        total_timesteps: environment steps to train for.
        seed: seed of PPO, the environments and their terrain draws.
        n_envs: number of environments; vec_env: ``"dummy"`` (one process) or ``"subproc"``.
        train_terrain_seeds: number of training terrains (seeds 0 .. n-1).
        terrain_level: terrain difficulty.
        reward, observation: environment reward set and observation layout.
        episode_seconds: training episode length [s]; policy_dt: policy period [s];
        randomize: perturb starts.
        gait: nominal gait parameters (a :class:`GaitParams` mapping or a gait YAML path, e.g. from
            ``examples/tune_gait.py``), or None for the robot's defaults.
        learning_rate ... log_std_init: PPO hyper-parameters (``net_arch`` for both networks).
        checkpoint_every, eval_every: in environment steps.
        eval_terrain_seeds: held-out terrains evaluated during training.
        eval_seconds: length of those evaluation trials [s].
    """

    env: str = "adaptive"
    total_timesteps: int = 1_000_000
    seed: int = 0
    n_envs: int = 8
    vec_env: str = "dummy"
    train_terrain_seeds: int = 200
    terrain_level: int = DEFAULT_LEVEL
    reward: str = "reference"
    observation: str = "reference"
    episode_seconds: float = 30.0
    policy_dt: float = 0.02
    randomize: bool = True
    gait: dict[str, float] | str | None = None
    learning_rate: float = 3e-4
    n_steps: int = 256
    batch_size: int = 512
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    net_arch: tuple[int, ...] = (128, 128)
    log_std_init: float = -0.5
    checkpoint_every: int = 100_000
    eval_every: int = 100_000
    eval_terrain_seeds: tuple[int, ...] = (10_000, 10_001, 10_002, 10_003)
    eval_seconds: float = 17.0

    def __post_init__(self) -> None:
        if self.env not in ENV_CLASSES:
            raise UnknownNameError("env", self.env, ENV_CLASSES)
        if self.vec_env not in ("dummy", "subproc"):
            raise UnknownNameError("vec_env", self.vec_env, ("dummy", "subproc"))
        if self.reward not in REWARD_SETS:
            raise UnknownNameError("reward set", self.reward, REWARD_SETS)
        if self.observation not in ("reference", "local"):
            raise UnknownNameError("observation", self.observation, ("reference", "local"))
        if self.terrain_level not in LEVELS:
            raise UnknownNameError("terrain level", str(self.terrain_level), [str(k) for k in LEVELS])
        positive_ints = (
            "total_timesteps",
            "n_envs",
            "train_terrain_seeds",
            "n_steps",
            "batch_size",
            "n_epochs",
            "checkpoint_every",
            "eval_every",
        )
        for name in positive_ints:
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ConfigError("TrainConfig", name, value, "integer >= 1")
        if self.train_terrain_seeds > HELD_OUT_SEED_START:
            raise ConfigError(
                "TrainConfig",
                "train_terrain_seeds",
                self.train_terrain_seeds,
                f"<= {HELD_OUT_SEED_START} (seeds above are held out)",
            )
        if any(s < HELD_OUT_SEED_START for s in self.eval_terrain_seeds):
            raise ConfigError(
                "TrainConfig",
                "eval_terrain_seeds",
                self.eval_terrain_seeds,
                f"seeds >= {HELD_OUT_SEED_START}, never used in training",
            )
        if (self.n_steps * self.n_envs) % self.batch_size != 0:
            raise ConfigError(
                "TrainConfig",
                "batch_size",
                self.batch_size,
                f"a divisor of n_steps * n_envs = {self.n_steps * self.n_envs}",
            )
        if not 0 < self.learning_rate < 1:
            raise ConfigError("TrainConfig", "learning_rate", self.learning_rate, "(0, 1)")
        if not 0 < self.gamma <= 1:
            raise ConfigError("TrainConfig", "gamma", self.gamma, "(0, 1]")
        if self.gait is not None:
            resolve_gait(self.gait)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """Build from a (YAML) mapping; unknown keys raise :class:`ConfigError`."""
        reject_unknown_fields("TrainConfig", (f.name for f in fields(cls)), data)
        values = dict(data)
        for key in ("net_arch", "eval_terrain_seeds"):
            if key in values:
                values[key] = tuple(int(v) for v in values[key])
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["net_arch"] = list(self.net_arch)
        d["eval_terrain_seeds"] = list(self.eval_terrain_seeds)
        return d

    def with_overrides(self, **values: Any) -> TrainConfig:
        return replace(self, **{k: v for k, v in values.items() if v is not None})


def load_config(name_or_path: str | Path) -> TrainConfig:
    """A preset from ``training/configs/<name>.yaml`` or a YAML file path."""
    p = Path(name_or_path)
    if not p.suffix:
        p = CONFIG_DIR / f"{name_or_path}.yaml"
    if not p.is_file():
        presets = sorted(f.stem for f in CONFIG_DIR.glob("*.yaml"))
        raise UnknownNameError("training configuration", str(name_or_path), presets)
    data = yaml.safe_load(p.read_text()) or {}
    return TrainConfig.from_dict(data)


def env_kwargs(config: TrainConfig, terrain_seeds: Sequence[int], episode_seconds: float | None = None) -> dict:
    """Keyword arguments of the environment class for ``config``."""
    return dict(
        terrain_seeds=list(terrain_seeds),
        terrain_level=config.terrain_level,
        reward=config.reward,
        observation=config.observation,
        episode_seconds=episode_seconds if episode_seconds is not None else config.episode_seconds,
        policy_dt=config.policy_dt,
        control_dt=min(config.policy_dt, 0.02),
        randomize=config.randomize,
        gait_params=config.gait,
    )


def make_env(
    config: TrainConfig, terrain_seeds: Sequence[int], episode_seconds: float | None = None
) -> QuadrupedWalkEnv:
    return ENV_CLASSES[config.env](**env_kwargs(config, terrain_seeds, episode_seconds))


def _env_factory(config: TrainConfig, rank: int) -> Callable[[], Any]:
    def _init() -> Any:
        from stable_baselines3.common.monitor import Monitor

        env = make_env(config, range(config.train_terrain_seeds))
        env.reset(seed=config.seed * 1000 + rank)
        return Monitor(env)

    return _init


def build_vec_env(config: TrainConfig) -> Any:
    """The training VecEnv (Monitor-wrapped environments on the training terrain pool)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    factories = [_env_factory(config, i) for i in range(config.n_envs)]
    if config.vec_env == "subproc":
        return SubprocVecEnv(factories, start_method="forkserver")
    return DummyVecEnv(factories)


# ---------------------------------------------------------------------------- checkpoints
def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def save_checkpoint(directory: Path, model: Any, vec_normalize: Any, step: int) -> Path:
    """Write ``directory/step_<step>/`` atomically (model, VecNormalize statistics, meta)."""
    directory.mkdir(parents=True, exist_ok=True)
    final = directory / f"step_{step:010d}"
    partial = directory / f"step_{step:010d}.partial"
    if partial.exists():
        shutil.rmtree(partial)
    partial.mkdir()
    model.save(partial / "model.zip")
    vec_normalize.save(str(partial / "vec_normalize.pkl"))
    meta = {
        "step": int(step),
        "files": {n: _sha256(partial / n) for n in ("model.zip", "vec_normalize.pkl")},
        "time": time.time(),
    }
    (partial / "meta.json").write_text(json.dumps(meta, indent=2))
    if final.exists():
        shutil.rmtree(final)
    os.replace(partial, final)
    return final


def verify_checkpoint(checkpoint: Path) -> dict:
    """Check a checkpoint directory is whole; return its meta. Raises :class:`CheckpointError`."""
    checkpoint = Path(checkpoint)
    if not checkpoint.is_dir():
        raise CheckpointError(checkpoint, "no such checkpoint directory")
    meta_path = checkpoint / "meta.json"
    if not meta_path.is_file():
        raise CheckpointError(meta_path, "missing: the checkpoint was not completely written")
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as exc:
        raise CheckpointError(meta_path, f"corrupt JSON ({exc})") from exc
    for name, digest in meta.get("files", {}).items():
        p = checkpoint / name
        if not p.is_file():
            raise CheckpointError(p, "missing")
        if _sha256(p) != digest:
            raise CheckpointError(p, "corrupt: its SHA-256 differs from the one recorded in meta.json")
    return meta


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint of a run (partial ones are ignored), or None."""
    ckpt_dir = Path(run_dir) / "checkpoints"
    if not ckpt_dir.is_dir():
        return None
    done = sorted(p for p in ckpt_dir.iterdir() if p.is_dir() and not p.name.endswith(".partial"))
    return done[-1] if done else None


def load_vec_normalize(path: Path, venv: Any) -> Any:
    """Load VecNormalize statistics onto ``venv``; raises :class:`CheckpointError` naming the file."""
    import pickle

    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(path, "VecNormalize statistics file is missing")
    try:
        return VecNormalize.load(str(path), venv)
    except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError) as exc:
        raise CheckpointError(path, f"cannot be read as VecNormalize statistics ({type(exc).__name__}: {exc})") from exc


def load_model(path: Path, env: Any = None) -> Any:
    """Load a PPO model zip; raises :class:`CheckpointError` naming the file."""
    import zipfile

    from stable_baselines3 import PPO

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(path, "model file is missing")
    try:
        return PPO.load(str(path), env=env, device="cpu")
    except (zipfile.BadZipFile, EOFError, KeyError, ValueError, RuntimeError) as exc:
        raise CheckpointError(path, f"cannot be read as a PPO model ({type(exc).__name__}: {exc})") from exc


# ---------------------------------------------------------------------------- policies
class LoadedPolicy:
    """A trained policy for evaluation: observation normalisation from its VecNormalize
    statistics, then the deterministic PPO action.

    Args:
        model_path: ``final_model.zip`` (or a checkpoint's ``model.zip``).
        normalize_path: its ``vec_normalize.pkl``.
    """

    def __init__(self, model_path: Path, normalize_path: Path) -> None:
        import pickle

        self.model = load_model(model_path)
        normalize_path = Path(normalize_path)
        if not normalize_path.is_file():
            raise CheckpointError(normalize_path, "VecNormalize statistics file is missing")
        try:
            with open(normalize_path, "rb") as fh:
                vn = pickle.load(fh)
        except (pickle.UnpicklingError, EOFError, AttributeError, ValueError, TypeError) as exc:
            raise CheckpointError(normalize_path, f"cannot be read ({type(exc).__name__}: {exc})") from exc
        self.obs_rms = vn.obs_rms
        self.clip_obs = float(vn.clip_obs)
        self.epsilon = float(vn.epsilon)
        n_obs = self.model.observation_space.shape[0]
        if self.obs_rms.mean.shape != (n_obs,):
            raise CheckpointError(
                normalize_path, f"statistics of shape {self.obs_rms.mean.shape}; model expects ({n_obs},)"
            )
        self.action_dim = int(self.model.action_space.shape[0])

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        norm = np.clip(
            (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
            -self.clip_obs,
            self.clip_obs,
        )
        action, _ = self.model.predict(norm.astype(np.float32), deterministic=True)
        return action


def evaluate_policy_rows(
    config: TrainConfig,
    policy: Callable[[np.ndarray], np.ndarray],
    terrain_seeds: Sequence[int],
    seconds: float,
    hip_height: float,
    label: str,
    reset_seed_start: int = 0,
    terrain_label: str = "rough (held out)",
) -> tuple[RowSummary, list[TrialResult]]:
    """Trials of ``policy`` in ``config``'s environment, one per terrain seed (a seed may repeat),
    with perturbed starts from reset seeds ``reset_seed_start + i``, summarised."""
    env = make_env(config, terrain_seeds, episode_seconds=seconds + 1.0)
    trials = [
        run_trial(env, policy, seconds=seconds, seed=reset_seed_start + i, terrain_seed=s)
        for i, s in enumerate(terrain_seeds)
    ]
    env.close()
    return RowSummary.from_trials(label, terrain_label, trials, hip_height), trials


# ---------------------------------------------------------------------------- run records
def package_versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in (
        "quadctl",
        "mujoco",
        "pin",
        "osqp",
        "qpsolvers",
        "casadi",
        "gymnasium",
        "stable-baselines3",
        "torch",
        "numpy",
    ):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass
class CurveRow:
    step: int
    wall_s: float
    episodes: int
    ep_reward_mean: float
    ep_length_s_mean: float
    eval_distance_mean: float = float("nan")
    eval_speed_mean: float = float("nan")
    eval_falls: float = float("nan")


@dataclass
class RunState:
    """Bookkeeping carried across a resume (stored in ``timing.json``)."""

    wall_s_before: float = 0.0
    curve: list[dict] = field(default_factory=list)


def write_curve(run_dir: Path, rows: list[dict]) -> None:
    if not rows:
        return
    with open(run_dir / "learning_curve.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)


def plot_curve(run_dir: Path, rows: list[dict]) -> None:
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["step"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    axes[0].plot(steps, [r["ep_reward_mean"] for r in rows])
    axes[0].set_title("training episode reward (mean of last 100)")
    axes[1].plot(steps, [r["ep_length_s_mean"] for r in rows])
    axes[1].set_title("training episode length [s simulated]")
    ev = [(r["step"], r["eval_distance_mean"], r["eval_falls"]) for r in rows if np.isfinite(r["eval_distance_mean"])]
    if ev:
        axes[2].plot([e[0] for e in ev], [e[1] for e in ev], "o-", label="distance [m]")
        axes[2].plot([e[0] for e in ev], [e[2] for e in ev], "x--", label="falls")
        axes[2].legend()
    axes[2].set_title("held-out terrain evaluation (17 s trials)")
    for ax in axes:
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(run_dir / "learning_curve.png", dpi=100)
    plt.close(fig)


def write_json_atomic(path: Path, data: dict) -> None:
    tmp = path.with_suffix(path.suffix + ".partial")
    tmp.write_text(json.dumps(data, indent=2))
    os.replace(tmp, path)


def command_line() -> str:
    return " ".join([Path(sys.executable).name, *sys.argv])


# ---------------------------------------------------------------------------- the training loop
def _make_callback(config: TrainConfig, run_dir: Path, state: RunState, t_start: float, hip_height: float) -> Any:
    from stable_baselines3.common.callbacks import BaseCallback

    class RunCallback(BaseCallback):
        """Checkpoints, held-out evaluation and the learning curve, by environment steps."""

        def __init__(self) -> None:
            super().__init__()
            self.next_ckpt = 0
            self.next_eval = 0

        def _on_training_start(self) -> None:
            n = self.model.num_timesteps
            self.next_ckpt = (n // config.checkpoint_every + 1) * config.checkpoint_every
            self.next_eval = (n // config.eval_every + 1) * config.eval_every

        def _on_step(self) -> bool:
            return True

        def _evaluate(self) -> tuple[float, float, float]:
            vn = self.model.get_env()

            def policy(obs: np.ndarray) -> np.ndarray:
                action, _ = self.model.predict(vn.normalize_obs(obs).astype(np.float32), deterministic=True)
                return action

            row, _ = evaluate_policy_rows(
                config, policy, config.eval_terrain_seeds, config.eval_seconds, hip_height, "policy"
            )
            return row.distance_mean, row.speed_mean, float(row.falls)

        def _on_rollout_end(self) -> None:
            n = self.model.num_timesteps
            infos = list(self.model.ep_info_buffer)
            row = CurveRow(
                step=int(n),
                wall_s=state.wall_s_before + time.time() - t_start,
                episodes=len(infos),
                ep_reward_mean=float(np.mean([e["r"] for e in infos])) if infos else float("nan"),
                ep_length_s_mean=float(np.mean([e["l"] for e in infos])) * config.policy_dt if infos else float("nan"),
            )
            if n >= self.next_eval:
                row.eval_distance_mean, row.eval_speed_mean, row.eval_falls = self._evaluate()
                self.logger.record("eval/distance_mean", row.eval_distance_mean)
                self.logger.record("eval/speed_mean", row.eval_speed_mean)
                self.logger.record("eval/falls", row.eval_falls)
                self.next_eval += config.eval_every
            state.curve.append(asdict(row))
            if n >= self.next_ckpt:
                save_checkpoint(run_dir / "checkpoints", self.model, self.model.get_env(), n)
                write_curve(run_dir, state.curve)
                write_json_atomic(
                    run_dir / "timing.json",
                    {
                        "wall_clock_s": row.wall_s,
                        "env_steps": int(n),
                        "complete": False,
                        "curve": state.curve,
                    },
                )
                self.next_ckpt += config.checkpoint_every

    return RunCallback()


def train(
    config: TrainConfig,
    run_dir: Path,
    resume: bool = False,
    progress_bar: bool = True,
    verbose: int = 0,
) -> dict:
    """Train (or resume) a run in ``run_dir``; returns the summary written to ``timing.json``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    state = RunState()
    venv = build_vec_env(config)
    if resume:
        ckpt = latest_checkpoint(run_dir)
        if ckpt is None:
            raise CheckpointError(run_dir / "checkpoints", "no complete checkpoint to resume from")
        verify_checkpoint(ckpt)
        vn = load_vec_normalize(ckpt / "vec_normalize.pkl", venv)
        vn.training = True
        model = load_model(ckpt / "model.zip", env=vn)
        model.tensorboard_log = str(run_dir / "tensorboard")
        timing_path = run_dir / "timing.json"
        if timing_path.is_file():
            old = json.loads(timing_path.read_text())
            state.curve = [r for r in old.get("curve", []) if r["step"] <= model.num_timesteps]
            state.wall_s_before = float(state.curve[-1]["wall_s"]) if state.curve else float(old.get("wall_clock_s", 0))
    else:
        (run_dir / "config.yaml").write_text(yaml.safe_dump(config.to_dict(), sort_keys=False))
        (run_dir / "command.txt").write_text(command_line() + "\n")
        write_json_atomic(run_dir / "versions.json", package_versions())
        vn = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=config.gamma, clip_obs=10.0)
        model = PPO(
            "MlpPolicy",
            vn,
            learning_rate=config.learning_rate,
            n_steps=config.n_steps,
            batch_size=config.batch_size,
            n_epochs=config.n_epochs,
            gamma=config.gamma,
            gae_lambda=config.gae_lambda,
            clip_range=config.clip_range,
            ent_coef=config.ent_coef,
            policy_kwargs=dict(net_arch=list(config.net_arch), log_std_init=config.log_std_init),
            tensorboard_log=str(run_dir / "tensorboard"),
            seed=config.seed,
            device="cpu",
            verbose=verbose,
        )
    hip_height = (resolve_gait(config.gait) or GaitParams()).body_height
    t_start = time.time()
    remaining = config.total_timesteps - model.num_timesteps
    if remaining > 0:
        model.learn(
            total_timesteps=remaining,
            callback=_make_callback(config, run_dir, state, t_start, hip_height),
            reset_num_timesteps=False,
            progress_bar=progress_bar,
            tb_log_name="ppo",
        )
    wall = state.wall_s_before + time.time() - t_start
    tmp_model = run_dir / "final_model.partial.zip"
    model.save(tmp_model)
    os.replace(tmp_model, run_dir / "final_model.zip")
    tmp_vn = run_dir / "vec_normalize.pkl.partial"
    vn.save(str(tmp_vn))
    os.replace(tmp_vn, run_dir / "vec_normalize.pkl")
    write_curve(run_dir, state.curve)
    plot_curve(run_dir, state.curve)
    summary = {
        "wall_clock_s": wall,
        "env_steps": int(model.num_timesteps),
        "env_steps_per_s": model.num_timesteps / wall if wall > 0 else float("nan"),
        "complete": True,
        "curve": state.curve,
    }
    write_json_atomic(run_dir / "timing.json", summary)
    vn.close()
    return summary
