"""The training run's stable-baselines3 callbacks: learning curve, validation evaluation and
checkpoints, scheduled by environment steps; torch's threads per phase of PPO."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from quadctl.envs.curriculum import CurriculumState, mean_levels
from quadctl.evaluation import evaluate_row, trial_specs
from quadctl.fileio import write_json_atomic
from quadctl.training.checkpoints import save_checkpoint
from quadctl.training.config import TrainConfig
from quadctl.training.records import CurveRow, RunState, SessionLog, read_sessions, sessions_summary, write_curve
from quadctl.validation import require_int


def validation_row(config: TrainConfig, policy) -> tuple[float, float, float]:
    """(mean distance [m], mean speed [m/s], falls) of ``policy`` on the configuration's validation
    terrains (``eval_terrain_seeds``, ``eval_seconds`` each, reset seeds 0, 1, ...; under a
    curriculum, on each of its kinds at the middle level: the means over all, the falls summed)."""
    seeds = config.eval_terrain_seeds
    specs = trial_specs(seeds, len(seeds), 0)
    rows = [
        evaluate_row(env, policy, specs, config.eval_seconds, "policy", label)[0]
        for label, env in config.env.validation_envs(config.eval_seconds, seeds)
    ]
    return (
        float(np.mean([r.distance_mean for r in rows])),
        float(np.mean([r.speed_mean for r in rows])),
        float(sum(r.falls for r in rows)),
    )


def curriculum_states(venv) -> list[CurriculumState | None]:
    """Each training environment's curriculum state (None where not started), through any VecEnv
    wrapper: the batched environment's members, or each environment of a Dummy/SubprocVecEnv."""
    while hasattr(venv, "venv"):  # VecNormalize and the like
        venv = venv.venv
    if hasattr(venv, "terrains"):  # BatchedWalkVecEnv
        return [t.curriculum for t in venv.terrains]
    return [t.curriculum for t in venv.get_attr("terrain")]


def run_timing(run_dir: Path, state: RunState, session: SessionLog, env_steps: int, complete: bool) -> dict:
    """The content of ``timing.json``: the wall time actually spent (the earlier sessions', from
    the session log, plus this one's so far), the steps, their rate, the sessions and the curve."""
    summary = sessions_summary(read_sessions(run_dir))
    wall = state.wall_s_before + session.wall_s()
    for s in summary["sessions"]:
        if s["session"] == session.session:  # this one as it is now (the log lags a heartbeat)
            s.update(wall_s=session.wall_s(), last_step=int(env_steps), complete=complete)
    return {
        "wall_clock_s": wall,
        "env_steps": int(env_steps),
        "env_steps_per_s": env_steps / wall if wall > 0 else float("nan"),
        "complete": complete,
        "redone_env_steps": summary["redone_env_steps"],
        "sessions": summary["sessions"],
        "curve": state.curve,
    }


class TorchThreads(BaseCallback):
    """Torch's CPU threads per phase of PPO: ``rollout`` while the rollout is collected (a policy
    forward per environment step, beside the environment's own physics threads), ``update`` for
    the gradient updates that follow it.

    Torch's OpenMP worker threads spin for a while after each parallel region before they sleep,
    so a multi-threaded forward between environment steps keeps a core busy that the batched
    environment's physics threads need (``benchmarks/bench.py``: PPO of the batched preset with
    two torch threads throughout against one while collecting).
    """

    def __init__(self, rollout: int, update: int) -> None:
        super().__init__()
        self.rollout = require_int("TorchThreads", "rollout", rollout, 1)
        self.update = require_int("TorchThreads", "update", update, 1)

    def _on_rollout_start(self) -> None:
        import torch

        torch.set_num_threads(self.rollout)

    def _on_rollout_end(self) -> None:
        import torch

        torch.set_num_threads(self.update)

    def _on_step(self) -> bool:
        return True


class RunCallback(BaseCallback):
    """At the end of every rollout: a learning-curve row, and under a curriculum each kind's mean
    level (logged as ``curriculum/<kind>_level``). Every ``eval_every`` steps, once the PPO update
    of that rollout's data is done (at the next rollout's start, or the end of training), a
    validation evaluation into that row (logged as ``eval/*`` with the next log dump, on one torch
    thread): the weights and normalisation a checkpoint of that step holds. At the start of the
    first rollout after every ``checkpoint_every`` steps (so after the update of the data collected
    so far): a checkpoint holding the curve and the timing, with both also written beside it.

    Args:
        config: the run's configuration.
        run_dir: the run directory.
        state: the curve and the earlier sessions' wall time (carried across resumes).
        session: this session's log (its start time and heartbeat).
    """

    def __init__(self, config: TrainConfig, run_dir: Path, state: RunState, session: SessionLog) -> None:
        super().__init__()
        self.config = config
        self.run_dir = Path(run_dir)
        self.state = state
        self.session = session
        self.next_ckpt = 0
        self.next_eval = 0
        self._eval_due = False  # the last curve row awaits its validation evaluation

    def _on_training_start(self) -> None:
        n = self.model.num_timesteps
        c = self.config
        self.next_ckpt = (n // c.checkpoint_every + 1) * c.checkpoint_every
        self.next_eval = (n // c.eval_every + 1) * c.eval_every

    def _on_step(self) -> bool:
        self.session.progress(self.model.num_timesteps)
        return True

    def _policy(self):
        vn = self.model.get_env()

        def policy(obs: np.ndarray) -> np.ndarray:
            action, _ = self.model.predict(vn.normalize_obs(obs).astype(np.float32), deterministic=True)
            return action

        return policy

    def _on_rollout_end(self) -> None:
        n = self.model.num_timesteps
        c, state = self.config, self.state
        infos = list(self.model.ep_info_buffer)
        row = CurveRow(
            step=int(n),
            wall_s=state.wall_s_before + self.session.wall_s(),
            episodes=len(infos),
            ep_reward_mean=float(np.mean([e["r"] for e in infos])) if infos else float("nan"),
            ep_length_s_mean=float(np.mean([e["l"] for e in infos])) * c.env.policy_dt if infos else float("nan"),
        )
        if n >= self.next_eval:
            self._eval_due = True
            self.next_eval += c.eval_every
        cur = c.env.terrain.curriculum
        if cur is not None:  # where the robots are: each kind's mean level over the environments
            for kind, level in mean_levels(curriculum_states(self.model.get_env()), cur.kinds).items():
                self.logger.record(f"curriculum/{kind}_level", level)
        state.curve.append(asdict(row))

    def _evaluate(self) -> None:
        """The validation evaluation of the last curve row, with the weights updated on its data."""
        import torch

        self._eval_due = False
        row = self.state.curve[-1]
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # as every evaluation script's
        try:
            row["eval_distance_mean"], row["eval_speed_mean"], row["eval_falls"] = validation_row(
                self.config, self._policy()
            )
        finally:
            torch.set_num_threads(threads)
        self.logger.record("eval/distance_mean", row["eval_distance_mean"])
        self.logger.record("eval/speed_mean", row["eval_speed_mean"])
        self.logger.record("eval/falls", row["eval_falls"])

    def _on_training_end(self) -> None:
        if self._eval_due:
            self._evaluate()

    def _on_rollout_start(self) -> None:
        if self._eval_due:
            self._evaluate()
        n = self.model.num_timesteps
        if n >= self.next_ckpt:
            self.checkpoint()
            self.next_ckpt = (n // self.config.checkpoint_every + 1) * self.config.checkpoint_every

    def checkpoint(self) -> None:
        """Write the checkpoint of the current step (the curve and the timing inside it), then the
        curve and ``timing.json`` beside it."""
        n = self.model.num_timesteps
        timing = run_timing(self.run_dir, self.state, self.session, n, complete=False)
        run_state = {"wall_clock_s": timing["wall_clock_s"], "curve": self.state.curve}
        save_checkpoint(self.run_dir / "checkpoints", self.model, self.model.get_env(), n, self.config.env, run_state)
        write_curve(self.run_dir, self.state.curve)
        write_json_atomic(self.run_dir / "timing.json", timing)
