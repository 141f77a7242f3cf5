"""The training loop: PPO (stable-baselines3) on the vectorised training environments, with
VecNormalize, checkpoints, validation evaluation and run records.

A run survives being killed at any moment (SIGKILL included):

- every write is atomic (:mod:`quadctl.fileio`), and what an interrupted write left behind
  (``.partial`` files and checkpoint directories) is removed when a session starts;
- every checkpoint holds the learning curve up to its step and the wall time spent so far, and a
  resume restores both from the checkpoint it starts from, so no row is lost or written twice;
- a resume starts from the newest checkpoint that verifies, setting aside (``.rejected``) and
  naming each newer one that does not, with the reason;
- each session (process) logs its start, a heartbeat every quarter second and its end to the
  append-only ``sessions.jsonl``: the run's wall time is the sum of its sessions', so the work a
  killed session did after its last checkpoint, which the next one redoes, counts as time spent;
- a finished run is not resumed (that would retrain and overwrite its final model) unless asked
  to be extended.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from quadctl.envs.walk import make_env
from quadctl.errors import CheckpointError, ConfigError, RunCompleteError
from quadctl.fileio import atomic_path, write_json_atomic, write_text_atomic
from quadctl.policy_format import POLICY_DIR, write_policy_dir
from quadctl.policy_format.sb3 import policy_data_from_sb3, source_versions
from quadctl.training.callbacks import RunCallback, TorchThreads, run_timing
from quadctl.training.checkpoints import (
    latest_checkpoint,
    list_checkpoints,
    load_model,
    load_vec_normalize,
    newest_verified_checkpoint,
    read_run_state,
    reject_checkpoint,
    remove_partials,
    save_checkpoint,
)
from quadctl.training.config import TrainConfig
from quadctl.training.records import (
    SESSIONS_FILE,
    RunState,
    SessionLog,
    command_line,
    package_versions,
    plot_curve,
    read_sessions,
    write_curve,
)

logger = logging.getLogger("quadctl.training")
CONFIG_FILE = "config.yaml"
TIMING_FILE = "timing.json"


def _env_factory(config: TrainConfig, rank: int) -> Callable[[], Any]:
    def _init() -> Any:
        from stable_baselines3.common.monitor import Monitor

        env = make_env(config.env)
        env.reset(seed=config.seed * 1000 + rank)
        return Monitor(env)

    return _init


def run_threads(config: TrainConfig) -> int:
    """CPU threads the run uses (``config.threads``, else every CPU)."""
    return config.threads if config.threads is not None else (os.cpu_count() or 1)


def torch_threads(config: TrainConfig) -> tuple[int, int]:
    """Torch's threads (while collecting rollouts, during the updates): one beside
    DummyVecEnv/SubprocVecEnv (the measured best); with the batched environment one while it
    steps (its physics threads hold the cores) and the run's threads for the updates, when the
    physics threads are idle (:class:`~quadctl.training.callbacks.TorchThreads`)."""
    return (1, run_threads(config)) if config.vec_env == "batched" else (1, 1)


def ppo_callbacks(config: TrainConfig, *first: Any) -> Any:
    """SB3's callback list of a run: ``first`` (in order), then :class:`TorchThreads` per
    :func:`torch_threads` (last, so that a validation evaluation at a rollout's end still runs on
    the rollout's threads)."""
    from stable_baselines3.common.callbacks import CallbackList

    return CallbackList([*first, TorchThreads(*torch_threads(config))])


def build_vec_env(config: TrainConfig) -> Any:
    """The training VecEnv of ``config.env`` with episode statistics (Monitor / VecMonitor)."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor

    if config.vec_env == "batched":
        from quadctl.envs.batched import BatchedWalkVecEnv

        return VecMonitor(BatchedWalkVecEnv(config.env, config.n_envs, n_threads=run_threads(config)))
    factories = [_env_factory(config, i) for i in range(config.n_envs)]
    if config.vec_env == "subproc":
        return SubprocVecEnv(factories, start_method="forkserver")
    return DummyVecEnv(factories)


def new_model(config: TrainConfig, venv: Any, run_dir: Path, verbose: int = 0) -> Any:
    """A fresh PPO model on ``venv`` (VecNormalize-wrapped) with the configuration's settings."""
    from stable_baselines3 import PPO

    model = PPO(
        "MlpPolicy",
        venv,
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
    # Member i's first episode from seed * n_envs + i (SB3 seeds it seed + i, which would give seed
    # s + 1 the episode streams of seed s's members 1 .. N-1): the seeds of a spread are independent.
    venv.seed(config.seed * config.n_envs)
    return model


def read_timing(run_dir: Path) -> dict | None:
    """The run's ``timing.json``, or None when it has none. :class:`CheckpointError` for a file
    that is not a JSON object (it is written atomically, so that is damage, not a kill)."""
    path = Path(run_dir) / TIMING_FILE
    if not path.is_file():
        return None
    try:
        timing = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CheckpointError(path, f"corrupt JSON ({exc})") from exc
    if not isinstance(timing, dict):
        raise CheckpointError(path, "allowed: a JSON object (wall_clock_s, env_steps, complete, curve)")
    return timing


def holds_run(run_dir: Path) -> bool:
    """``run_dir`` holds (part of) a training run: its configuration, session log or a checkpoint."""
    run_dir = Path(run_dir)
    return (run_dir / CONFIG_FILE).is_file() or (run_dir / SESSIONS_FILE).is_file() or bool(list_checkpoints(run_dir))


def _check_resumable(run_dir: Path, config: TrainConfig, extend: bool) -> None:
    """:class:`RunCompleteError` for a finished run unless ``extend``; :class:`ConfigError` for an
    extension that does not raise the budget past the steps done."""
    timing = read_timing(run_dir)
    if timing is None or not timing.get("complete"):
        return
    done = int(timing.get("env_steps", 0))
    if not extend:
        raise RunCompleteError(run_dir, done, config.total_timesteps)
    if config.total_timesteps <= done:
        raise ConfigError(
            "train(extend=True)", "total_timesteps", config.total_timesteps, f"more than the {done} steps done"
        )


def _resume_point(run_dir: Path) -> tuple[Path | None, list[dict]]:
    """The checkpoint to resume from (None: none yet, start from step 0) and the newer ones skipped
    (set aside as ``.rejected``), each with its reason."""
    ckpt, skipped = newest_verified_checkpoint(run_dir)
    if ckpt is None and skipped:  # nothing to fall back to: leave them as they are for a look
        raise CheckpointError(
            run_dir / "checkpoints",
            f"no complete checkpoint to resume from: none of the {len(skipped)} verifies (newest: {skipped[0][1]})",
        )
    if ckpt is None:
        if not (run_dir / CONFIG_FILE).is_file():
            raise CheckpointError(run_dir / "checkpoints", "no complete checkpoint to resume from (and no config.yaml)")
        logger.warning("run %s has no checkpoint yet: starting it again from step 0", run_dir)
    notes = []
    for bad, problem in skipped:
        moved = reject_checkpoint(bad)
        logger.warning("skipped checkpoint %s (set aside as %s): %s", bad.name, moved.name, problem)
        notes.append({"checkpoint": bad.name, "problem": problem, "moved_to": moved.name})
    return ckpt, notes


def _restore_state(run_dir: Path, ckpt: Path | None, step: int) -> RunState:
    """The curve up to ``step`` (from the checkpoint's ``run_state.json``; from ``timing.json``
    for a checkpoint written before it) and the wall time the earlier sessions spent (from the
    session log; from the checkpoint or ``timing.json`` for a run written before it)."""
    state = RunState()
    run_state = read_run_state(ckpt) if ckpt is not None else None
    timing = read_timing(run_dir) or {}
    if run_state is not None:
        state.curve = list(run_state["curve"])
    else:
        state.curve = [r for r in timing.get("curve", []) if isinstance(r, dict) and r.get("step", 0) <= step]
    sessions = read_sessions(run_dir)
    if sessions:
        state.wall_s_before = sum(s.wall_s for s in sessions)
    elif run_state is not None:
        state.wall_s_before = float(run_state["wall_clock_s"])
    elif state.curve:
        state.wall_s_before = float(state.curve[-1]["wall_s"])
    return state


def train(
    config: TrainConfig,
    run_dir: Path,
    resume: bool = False,
    progress_bar: bool = True,
    verbose: int = 0,
    command: str | None = None,
    *,
    extend: bool = False,
    started_at: float | None = None,
) -> dict:
    """Train (or resume) a run in ``run_dir``; returns the summary written to ``timing.json``.

    Args:
        config: the run's configuration (on resume: the stored one, its budget possibly raised).
        run_dir: the run directory; a new run needs one that holds no run yet.
        resume: continue from the newest checkpoint that verifies (see the module docstring):
            it unpickles that checkpoint's SB3 files (they hold the optimiser state), after checking
            their SHA-256s against ``meta.json``, so it trusts ``run_dir`` as a run you made.
        progress_bar, verbose: SB3's.
        command: recorded in ``command.txt`` (default: this process's command line).
        extend: with ``resume``, continue a finished run to ``config.total_timesteps`` (which must
            exceed the steps it finished with); without it a finished run raises
            :class:`RunCompleteError` and is left as it is.
        started_at: wall-clock time (``time.time()``) this session's work started, counted in the
            run's wall time (default: now; the command line passes its process's start).

    The run ends with SB3's ``final_model.zip`` and ``vec_normalize.pkl``, beside them the same
    policy in the pickle-free format (``policy/``), and a checkpoint of the final step.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    started_at = time.time() if started_at is None else float(started_at)
    # The model is built (its orthogonal initialisation's QR gives other bits on another thread
    # count) and updated on the update's threads; the callback switches to the rollout's while
    # collecting.
    torch.set_num_threads(torch_threads(config)[1])
    run_dir = Path(run_dir)
    if resume:
        if not run_dir.is_dir():
            raise CheckpointError(run_dir, "no such run directory; allowed: a directory a training run wrote")
        _check_resumable(run_dir, config, extend)
    elif holds_run(run_dir):
        raise CheckpointError(run_dir, "already holds a training run; allowed: resume it, or a new run directory")
    run_dir.mkdir(parents=True, exist_ok=True)
    for p in remove_partials(run_dir):
        logger.warning("removed %s, left by an interrupted write", p)
    ckpt, skipped = _resume_point(run_dir) if resume else (None, [])
    venv = build_vec_env(config)
    if ckpt is not None:
        vn = load_vec_normalize(ckpt / "vec_normalize.pkl", venv)
        vn.training = True
        model = load_model(ckpt / "model.zip", env=vn)
        model.tensorboard_log = str(run_dir / "tensorboard")
        logger.info("resuming %s from %s (%d environment steps)", run_dir, ckpt.name, model.num_timesteps)
    else:
        vn = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=config.gamma, clip_obs=10.0)
        model = new_model(config, vn, run_dir, verbose)
    start_step = int(model.num_timesteps)
    state = _restore_state(run_dir, ckpt, start_step) if resume else RunState()
    stored = yaml.safe_dump(config.to_dict(), sort_keys=False)
    config_path = run_dir / CONFIG_FILE
    if not config_path.is_file() or config_path.read_text() != stored:
        write_text_atomic(config_path, stored)  # a new run, or a resumed one with a raised budget
    if not resume or not (run_dir / "command.txt").is_file():  # a new run (or one begun from a bare config)
        write_text_atomic(run_dir / "command.txt", (command or command_line()) + "\n")
        write_json_atomic(run_dir / "versions.json", package_versions())
    session = SessionLog(
        run_dir, started_at, start_step, None if ckpt is None else ckpt.name, {"skipped": skipped} if skipped else None
    )
    complete = False
    try:
        callback = ppo_callbacks(config, RunCallback(config, run_dir, state, session))
        remaining = config.total_timesteps - model.num_timesteps
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callback,
                reset_num_timesteps=False,
                progress_bar=progress_bar,
                tb_log_name="ppo",
            )
        n = int(model.num_timesteps)
        session.progress(n)
        last = latest_checkpoint(run_dir)
        if last is None or int(last.name.removeprefix("step_")) != n:
            timing = run_timing(run_dir, state, session, n, complete=False)
            run_state = {"wall_clock_s": timing["wall_clock_s"], "curve": state.curve}
            save_checkpoint(run_dir / "checkpoints", model, vn, n, config.env, run_state)
        with atomic_path(run_dir / "final_model.zip") as tmp:
            model.save(tmp)
        with atomic_path(run_dir / "vec_normalize.pkl") as tmp:
            vn.save(str(tmp))
        # Beside SB3's pickles, the same policy in the pickle-free format that evaluation loads.
        source = {"final_step": n, "versions": source_versions()}
        write_policy_dir(run_dir / POLICY_DIR, policy_data_from_sb3(model, vn, config.env, source))
        write_curve(run_dir, state.curve)
        plot_curve(run_dir, state.curve)
        summary = run_timing(run_dir, state, session, n, complete=True)
        write_json_atomic(run_dir / TIMING_FILE, summary)
        complete = True
    finally:
        session.close(complete=complete)
        vn.close()
    return summary
